"""Task sections: the paper's periodic point-to-point task at fixed frequencies, and an environment
that changes during the run (how fast the force prediction recovers)."""
from . import section
from .runner import table, mean, pm, num
from .bilateral import act_pooled, run_point

# (label, --set list) of the force predictors compared on the task scenarios
TASK_PREDICTORS = [
    ("R-BMFLC (paper's method)", ["compensator.predictor=rbmflc"]),
    ("adaptive bank (with the model member)", ["compensator.predictor=adaptive"]),
    ("model-mediated (as shipped)", ["compensator.predictor=model"]),
]
FREQUENCIES = ["0.25", "0.5", "1"]
STIFF_ARM = ["operator.stiffness=600", "operator.damping=40"]


def _cell(r):
    return f"{pm(r, 'paired_force_error_pct')} / {act_pooled(r)}"


@section("periodic", "The paper's periodic task: one target, fixed switching frequency")
def periodic(ctx):
    rows = []
    for arm_label, arm in [("default arm", []), ("stiff arm (600 N/m, 40 N·s/m)", STIFF_ARM)]:
        for f in FREQUENCIES:
            sets = [f"operator.switch_hz={f}"] + arm
            runs = [run_point(ctx, "task_periodic_one_port", sets + s) for _, s in TASK_PREDICTORS]
            orc = runs[0]
            rows.append([f"{f} Hz, {arm_label}",
                         f"{pm(orc, 'oracle_force_error_pct')} / {act_pooled(orc, 'oracle_activation')}"] +
                        [_cell(r) for r in runs])
    body = [table(["switching frequency, arm", "oracle"] + [lab for lab, _ in TASK_PREDICTORS], rows)]
    body.append(f"`scenarios/task_periodic_one_port.toml`: home and one target 5 cm into the wall (0.27 m), the target "
                "switching at the given frequency (one move per 1/f s), the Fig. 19 delay (triangular 60–100 ms each "
                "way), one-port, switch-on at 12 s. Each cell: paired force-error change (mean ± std over "
                f"{ctx.seeds} seeds) / pooled activation change. The seeds differ only in sensor noise and the "
                "devices' quantisation: the task itself is periodic. The paper's hardware runs of this task report "
                "-40 % / -79 % at ξ = 1.2 (Fig. 19(b)).")
    return "\n\n".join(body), []


@section("wall_change", "An environment that changes during the run: recovery of the force prediction")
def wall_change(ctx):
    sc = "task_wall_moves_one_port"
    same = ["environment.changed_position=0.22", "environment.changed_stiffness=400"]
    variants = [(lab, s) for lab, s in TASK_PREDICTORS] + [("model-mediated, the wall left as it was (control)", same)]
    rows = []
    for lab, sets in variants:
        r = run_point(ctx, sc, sets)
        rows.append([lab, pm(r, "paired_force_error_pct"), act_pooled(r),
                     pm(r, "recovery_s", digits=2, unit=" s", sign=False), num(mean(r, "recovered"), 2)])
    body = [table(["force predictor", "paired force error", "activation (pooled)", "recovery after the change",
                   "fraction recovered"], rows)]
    body.append(f"`scenarios/{sc}.toml`: the Fig. 19 condition, and at 18 s the wall moves 2 cm closer (0.20 m) and "
                f"stiffens to 800 N/m. {ctx.seeds} seeds. Recovery: from the first contact after the change until the "
                "0.1 s RMS of the prediction error (f_compensated − f_env) is back within 2× its steady level (the 95th "
                "percentile of that RMS over the 4 s before the change) and stays there for 1 s "
                "(`src/simulate/change_recovery.hpp`); the control row is the same run with the \"change\" leaving the "
                "wall as it was, the metric's own floor. Each predictor is measured against its own steady level.")
    return "\n\n".join(body), []
