"""RESULTS.md's sections. A section is one function decorated with @section: it runs its commands
through the Ctx it is given, parses the tools' output and returns (Markdown body, glance rows);
a glance row is [what, paper, ours] for the table at the top of RESULTS.md. To add a section,
write such a function in one of the modules listed in MODULES (or a new one, added there); its
place in RESULTS.md is its place in that order."""

SECTIONS = []
MODULES = ["offline", "unilateral", "bilateral", "predictors", "tasks", "studies"]


class Section:
    def __init__(self, key, title, fn, optional):
        self.key, self.title, self.fn, self.optional = key, title, fn, optional


def section(key, title, optional=None):
    """optional = the --with name that runs the section; sections without it always run."""
    def register(fn):
        SECTIONS.append(Section(key, title, fn, optional))
        return fn
    return register
