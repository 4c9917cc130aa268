"""The speed benchmark's summary: the throughput targets against a run, and where the time of a
vector step goes, from the rows of ``results/speed.csv`` (``speed.py`` writes it at the end of
``results/speed.md``; the documentation includes it)."""

from __future__ import annotations

from timing import WORKLOADS

ARM = "PrismaticArm-v0"

# The throughput targets of the speed and cold-start issues (N = 4096, one thread).
TARGET_MAKE_PENDULUM = 1.7  # one env through make, effort mode, × Pendulum-v1
TARGET_MAKE_REACHER = 4.0  # the same, × Reacher-v5
TARGET_VECTOR_RATE = 2_000_000  # env-steps/s
TARGET_VECTOR_CARTPOLE = 0.25  # × CartPole-v1's native vector env
TARGET_VECTOR_SYNC = 50.0  # × SyncVectorEnv of the single env
SUMMARY_N = 4096
BLOCK_RHS = 6  # right-hand sides per lane in the block step: first stage, break-away, RK4


def _missed(measured: float, target: float) -> str:
    if measured >= target:
        return "met"
    if measured >= target / 2:
        short = 100 * (1 - measured / target)
        return f"missed by {short:.1f} %" if short < 1 else f"missed by {short:.0f} %"
    return f"missed by {target / measured:.1f}×"


def summary_markdown(rows: list[dict[str, str]]) -> str:
    """The README's speed summary, from the rows of ``speed.csv`` (as written, strings): the
    targets against this run, where the time of a vector step goes, and the figures the prose
    quotes. ``tests/test_benchmark_scripts.py`` checks the README's copy against the committed
    CSV."""
    by = {(r["section"], r["case"]): r for r in rows}

    def num(section: str, case: str, key: str) -> float:
        return float(by[(section, case)][key])

    def mill(rate: float) -> str:
        return f"{rate / 1e6:.2f} million"

    make = ("single", f"{ARM} (effort), make")
    vs_pend = num(*make, "vs Pendulum-v1")
    has_reacher = by[make].get("vs Reacher-v5", "") != ""
    vs_reacher = num(*make, "vs Reacher-v5") if has_reacher else float("nan")
    residual = num("single", f"{ARM} (residual), make", "vs Pendulum-v1")
    vec = ("vector", f"N={SUMMARY_N}")
    rate = num(*vec, "steps_per_s")
    ns = num(*vec, "ns_per_env_step")
    sync = num(*vec, "vs SyncVectorEnv")
    cart = num(*vec, "vs CartPole-v1 native")
    work = {r["case"]: r for r in rows if r["section"] == "workload"}
    names = [label for label, _, _ in WORKLOADS]
    uniform, small, _, baseline, smooth = (work[n] for n in names)
    kern = {r["case"]: r for r in rows if r["section"] == "kernel"}

    def kns(prefix: str) -> float:
        return float(next(v for k, v in kern.items() if k.startswith(prefix))["ns_per_state_step"])

    scalar = kns("  + end-of-step outputs")
    block = kns("vectorized block step")
    fused = kns("fused compiled env step")
    whole = kns("whole vector env step (infos")
    calm = kns("whole vector env step, friction='none'")
    rhs_free, rhs_chain = (
        kns("one right-hand side, independent"),
        kns("one right-hand side, chained"),
    )
    valid = float(kern["block step valid share"]["share"])
    locate = kns("locate block")
    located = float(kern["locate block valid share"]["share"])
    two = {n: num("vector", f"N={n}", "two_over_one") for n in (1024, 4096, 16384)}
    busy = [num("vector", f"N={n}", "two_threads_cores_busy") for n in (1024, 4096, 16384)]
    reacher = f", {vs_reacher:.2f}×" if has_reacher else " (Reacher-v5 not installed)"
    make_ok = _missed(vs_pend, TARGET_MAKE_PENDULUM)
    if not has_reacher:
        make_ok += " for Pendulum-v1; Reacher-v5 not measured"
    elif vs_reacher < TARGET_MAKE_REACHER:
        make_ok += "; Reacher-v5: " + _missed(vs_reacher, TARGET_MAKE_REACHER)
    sync_ns = ns * sync / 1e3
    cart_ns = ns * cart
    bound = "its work rather than by latency" if rhs_chain < 1.15 * rhs_free else "latency"
    lines = [
        f"**Against the targets** (N = {SUMMARY_N}, one thread, default settings and accuracy, "
        "random actions; `results/speed.csv` of the run above):",
        "",
        "| target | measured | |",
        "|---|---|---|",
        f"| one env through `make`, effort: ≥ {TARGET_MAKE_PENDULUM}× Pendulum-v1 and "
        f"≥ {TARGET_MAKE_REACHER:.0f}× Reacher-v5 | {vs_pend:.2f}×{reacher} | {make_ok} |",
        f"| one env through `make`, residual: ≥ 1× Pendulum-v1 | {residual:.2f}× "
        f"| {_missed(residual, 1.0)} |",
        f"| vector env: ≥ {TARGET_VECTOR_RATE:,} env-steps/s | {rate:,.0f} ({ns:.0f} ns) under "
        f"uniform random efforts; {mill(float(small['steps_per_s']))} under small random "
        f"efforts, {mill(float(baseline['steps_per_s']))} under the residual baseline "
        f"| {_missed(rate, TARGET_VECTOR_RATE)} under uniform random efforts |",
        f"| vector env: ≥ {TARGET_VECTOR_CARTPOLE}× CartPole-v1's native vector env "
        f"| {cart:.2f}× (CartPole: {cart_ns:.0f} ns per env-step, so the target is "
        f"{cart_ns / TARGET_VECTOR_CARTPOLE:.0f} ns) "
        f"| {_missed(cart, TARGET_VECTOR_CARTPOLE)} |",
        f"| vector env: ≥ {TARGET_VECTOR_SYNC:.0f}× `SyncVectorEnv` of this env | {sync:.0f}× "
        f"(Sync: {sync_ns:.0f} µs per env-step) | {_missed(sync, TARGET_VECTOR_SYNC)} |",
        f"| 1 → 2 threads | {two[4096]:.2f}× at N = 4096 ({two[1024]:.2f}×, {two[16384]:.2f}× at "
        f"1024, 16384), {min(busy):.2f}–{max(busy):.2f} cores busy | measured |",
        "",
        f"**Where the time goes** (N = {SUMMARY_N} under uniform random efforts, ns per "
        "env-step, the same run):",
        "",
        "| | ns |",
        "|---|---|",
        f"| the scalar kernel alone on the env's states (RK4, events located, outputs) "
        f"| {scalar:.0f} |",
        f"| the vectorized block step alone on the same rows, every lane ({BLOCK_RHS} "
        f"right-hand sides) | {block:.0f} |",
        f"| share of lanes it leaves valid (no event inside the period) | {100 * valid:.0f} % |",
        f"| the locate block alone on the rows it leaves, in full blocks | {locate:.0f} |",
        f"| share of those rows the locate block takes (one event located) | "
        f"{100 * located:.1f} % |",
        "| the fused compiled env step (block step, locate block, scalar step of the rows "
        f"left, task, autoreset) | {fused:.0f} |",
        f"| the whole vector env step (+ Python: infos, fresh arrays) | {whole:.0f} |",
        f'| the same env step with `friction="none"` (no stick/slip events) | {calm:.0f} |',
        "",
        f"One scalar right-hand side (M, c, g, N, the friction–N solve) costs {rhs_free:.0f} ns "
        f"on independent states and {rhs_chain:.0f} ns chained on the previous one's result as "
        f"inside RK4, so the scalar kernel is bound by {bound}; in vector lanes the same work "
        f"costs about {block / BLOCK_RHS:.0f} ns per right-hand side. In "
        f"{100 * (1 - valid):.0f} % of the lanes the slider stops or reverses inside the period; "
        "such a row costs the block step's lane plus a lane of the locate block, which "
        "locates the event as the scalar stepper does, in vector lanes, and takes "
        f"{100 * located:.1f} % of them (the others take the scalar step): under uniform "
        "random efforts an env step does "
        f"{float(uniform['rk4_per_env_step']):.2f} RK4 steps and "
        f"{float(uniform['rhs_per_env_step']):.1f} right-hand sides, against "
        f"{float(smooth['rk4_per_env_step']):.2f} and {float(smooth['rhs_per_env_step']):.1f} "
        f"without friction events. Under actions a policy is likelier to take the events are "
        f"rarer: {mill(float(small['steps_per_s']))} env-steps/s with small random efforts "
        f"(× 0.1), {mill(float(baseline['steps_per_s']))} with the residual baseline "
        f"({float(baseline['rk4_per_env_step']):.2f} RK4 steps per env step).",
    ]
    return "\n".join(lines) + "\n"
