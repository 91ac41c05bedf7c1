"""What the FMI state machine costs per macro step (fmus/common/fmi_adapter.py).

Run:  python benchmarks/bench_fmi_guard.py [--cycles 2000] [--rounds 15]

One cycle is what a coupling iteration asks of one FMU: restore a state, set two inputs, step,
read six outputs. It is timed on the adapter objects themselves (what pythonfmu calls), once through
the guarded methods and once through the same methods unwrapped (``__wrapped__``: no state checks,
no finiteness checks), alternating in rounds within one process; the median of the per-round ratios
is printed, since this machine's speed drifts by tens of per cent between runs.
"""
import argparse
import statistics
import time

from fmus.hull.tlp_hull_fmu import TlpHull
from fmus.tendon.tlp_tendon_beam_fmu import TlpTendonBeam
from fmus.tendon.tlp_tendon_spring_fmu import TlpTendonSpring


def _slave(cls):
    s = cls(instance_name="bench", resources="/tmp", visible=False)
    s.setup_experiment(0.0, None, None)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    return s


def _cycle(s, raw: bool):
    names = {v.name: vr for vr, v in s.vars.items()}
    vin = [names["hinge_fx"], names["hinge_fy"]]
    vout = [vr for vr, v in s.vars.items() if v.causality.name == "output"][:6]
    fx = s.get_real([names["hinge_fx"]])[0]
    state = s._get_fmu_state()
    cls = type(s)

    def m(name):
        f = getattr(cls, name)
        return (f.__wrapped__ if raw else f).__get__(s)
    restore, set_real, do_step, get_real = m("_set_fmu_state"), m("set_real"), m("do_step"), m("get_real")

    def run(n):
        t0 = time.perf_counter()
        for _ in range(n):
            restore(state)
            set_real(vin, [fx, 0.0])
            do_step(0.0, 0.05)
            get_real(vout)
        return (time.perf_counter() - t0) / n
    return run


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cycles", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=15)
    a = ap.parse_args()
    print(f"one cycle = restore state + set 2 inputs + step 0.05 s + get 6 outputs; {a.rounds} rounds of "
          f"{a.cycles} cycles, guarded and unguarded alternating")
    for cls in (TlpTendonSpring, TlpHull, TlpTendonBeam):
        s = _slave(cls)
        guarded, raw = _cycle(s, False), _cycle(s, True)
        guarded(50), raw(50)        # compiled kernels loaded, caches warm
        g, r = [], []
        for _ in range(a.rounds):
            g.append(guarded(a.cycles))
            r.append(raw(a.cycles))
        ratio = statistics.median(x / y for x, y in zip(g, r))
        print(f"{cls.__name__:16s} guarded {statistics.median(g) * 1e6:7.1f} us, unguarded "
              f"{statistics.median(r) * 1e6:7.1f} us per cycle: ratio {ratio:.3f} (median of rounds), "
              f"{(statistics.median(g) - statistics.median(r)) * 1e6:+.1f} us")


if __name__ == "__main__":
    main()
