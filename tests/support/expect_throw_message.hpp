#pragma once
// EXPECT_THROW_MESSAGE(statement, Exception, "substring"): the statement throws `Exception` (or a
// subclass) whose what() contains the substring and is one line (the tools print it as is).
#include <gtest/gtest.h>

#include <string>

#define PHASELEAD_EXPECT_THROW_MESSAGE_IMPL(statement, exception_type, substring, fail)                     \
  do {                                                                                                       \
    bool phaselead_threw_ = false;                                                                           \
    try {                                                                                                    \
      statement;                                                                                             \
    } catch (const exception_type& phaselead_e_) {                                                           \
      phaselead_threw_ = true;                                                                               \
      const std::string phaselead_m_ = phaselead_e_.what();                                                  \
      if (phaselead_m_.find(substring) == std::string::npos)                                                 \
        fail() << #statement << " threw \"" << phaselead_m_ << "\", which lacks \"" << (substring) << "\"";  \
      else if (phaselead_m_.find('\n') != std::string::npos)                                                 \
        fail() << #statement << " threw a multi-line message: \"" << phaselead_m_ << "\"";                   \
    }                                                                                                        \
    if (!phaselead_threw_) fail() << #statement << " did not throw " #exception_type;                       \
  } while (false)

#define EXPECT_THROW_MESSAGE(statement, exception_type, substring) \
  PHASELEAD_EXPECT_THROW_MESSAGE_IMPL(statement, exception_type, substring, ADD_FAILURE)
#define ASSERT_THROW_MESSAGE(statement, exception_type, substring) \
  PHASELEAD_EXPECT_THROW_MESSAGE_IMPL(statement, exception_type, substring, FAIL)
