"""The Python package against the command line it wraps (issue 20).

The reference is the ``bogieopt`` binary (``BOGIEOPT_BIN``, default
``target/release/bogieopt`` of this repository, built by ``cargo test --release``): a
separate process, so these tests compare the package with the command as users run it.
Runs are kept short (30-50 m of track): the numbers are compared bit for bit, which
needs no long runs.
"""

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import bogieopt

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("BOGIEOPT_BIN", str(ROOT / "target" / "release" / "bogieopt"))

CANDS = {
    "scenario": ["P1", "P3", "P5", "P2"],
    "cx": [1e5, 2.5e5, 0.0, 5e5],
    "cy": [1e3, 1.2345e4, 3e5, 0.0],
    "cz": [1e5, 4e4, 1e4, 5e5],
    "speed": [30.0, 20.0, 15.5, 25.0],
    "seed": [1, 2, 3, 4],
}


def cli(args, cwd=None):
    if not os.path.exists(BIN):
        pytest.fail(f"the bogieopt binary is not at {BIN}: run `cargo build --release` first or set BOGIEOPT_BIN")
    return subprocess.run([BIN] + args, capture_output=True, text=True, cwd=cwd)


def write_csv(path, cands):
    cols = list(cands)
    with open(path, "w") as f:
        f.write(",".join(cols) + "\n")
        for i in range(len(cands[cols[0]])):
            f.write(",".join(repr(cands[c][i]) if isinstance(cands[c][i], float) else str(cands[c][i]) for c in cols) + "\n")


def batch_json(tmp_path, backend, extra=()):
    p = tmp_path / "in.csv"
    write_csv(p, CANDS)
    r = cli(["batch", "--input", str(p), "--json", "--length", "40", "--run-in", "10", "--backend", backend, *extra])
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)["results"]


def same_bits(a, b):
    return np.array_equal(np.asarray(a, dtype=np.float64).view(np.uint64), np.asarray(b, dtype=np.float64).view(np.uint64))


@pytest.mark.parametrize("backend", ["scalar", "scalar-f32", "simd", "simd-f32"])
def test_evaluate_matches_batch_bit_for_bit(tmp_path, backend):
    ref = batch_json(tmp_path, backend)
    got = bogieopt.evaluate(CANDS, length=40, run_in=10, backend=backend)
    assert list(got["status"]) == [r["status"] for r in ref]
    for k in ["wear", "comfort", "safety", "safety_limit", "max_lateral_displacement", "instability_rms", "max_y_over_q", "wear_flange"]:
        want = [r[k] if r[k] is not None else np.nan for r in ref]
        assert same_bits(got[k], want), (k, got[k], want)
    # Input order and the input columns come back.
    assert list(got["scenario"]) == CANDS["scenario"]
    assert same_bits(got["cy"], CANDS["cy"])


def test_evaluate_matches_batch_on_the_gpu(tmp_path):
    # lavapipe in CI (.ci/run installs it and sets BOGIEOPT_REQUIRE_GPU=1): no adapter fails.
    try:
        got = bogieopt.evaluate(CANDS, length=40, run_in=10, backend="gpu")
    except ValueError as e:
        if os.environ.get("BOGIEOPT_REQUIRE_GPU") == "1":
            raise
        pytest.skip(f"no GPU adapter: {e}")
    ref = batch_json(tmp_path, "gpu")
    for k in ["wear", "comfort", "safety"]:
        assert same_bits(got[k], [r[k] for r in ref]), k


def test_evaluate_returns_the_bogies_bodies_as_batch_does(tmp_path):
    # model="bogie": each body's numbers (BOGIE_OUTPUTS) bit for bit those of batch --json's
    # wheelsets and frame; the wheelsets' parts of wear add up to it.
    ref = batch_json(tmp_path, "simd", ["--model", "bogie"])
    got = bogieopt.evaluate(CANDS, length=40, run_in=10, backend="simd", model="bogie")
    assert set(bogieopt.BOGIE_OUTPUTS) <= set(got)
    pick = {
        "lead_wear": lambda r: r["wheelsets"][0]["wear"],
        "trail_safety": lambda r: r["wheelsets"][1]["safety"],
        "lead_mean_yaw": lambda r: r["wheelsets"][0]["yaw"]["mean"],
        "frame_max_y": lambda r: r["frame"]["y"]["max"],
    }
    for k, f in pick.items():
        assert same_bits(got[k], [f(r) for r in ref]), k
    assert same_bits(got["lead_wear"] + got["trail_wear"], got["wear"])
    wheelset = bogieopt.evaluate(CANDS, length=40, run_in=10, backend="simd")
    assert "lead_wear" not in wheelset


def test_evaluate_takes_a_list_of_dicts_and_dotted_parameters():
    rows = [dict(scenario="P1", cx=1e5, cy=1e3, cz=1e5, speed=30.0, seed=1, **{"contact.mu": mu}) for mu in (0.15, 0.3)]
    got = bogieopt.evaluate(rows, length=30, run_in=10)
    base = bogieopt.evaluate({k: [v] for k, v in rows[0].items() if k != "contact.mu"}, length=30, run_in=10)
    assert same_bits(got["wear"][:1], base["wear"])  # mu = 0.15 is the default
    assert got["wear"][1] != got["wear"][0]
    assert got["ok"].dtype == bool and got["ok"].all()


def test_bad_inputs_raise_value_error_naming_the_field():
    bad = dict(CANDS, cx=[-1.0, 1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="damping.cx"):
        bogieopt.evaluate(bad, length=30)
    with pytest.raises(ValueError, match="scenario"):
        bogieopt.evaluate(dict(CANDS, scenario=["P9", "P1", "P1", "P1"]), length=30)
    with pytest.raises(ValueError, match="lacks column `seed`"):
        bogieopt.evaluate({k: v for k, v in CANDS.items() if k != "seed"}, length=30)
    with pytest.raises(ValueError, match="--length"):
        bogieopt.evaluate(CANDS, length=-5)
    with pytest.raises(ValueError, match="--backend"):
        bogieopt.evaluate(CANDS, backend="quantum")
    with pytest.raises(ValueError, match="contact.mu"):
        bogieopt.evaluate(CANDS, length=30, config={"contact": {"mu": float("nan")}})
    with pytest.raises(ValueError):
        bogieopt.evaluate(CANDS, length=30, config="[contact\nmu = 0.3")  # malformed TOML
    with pytest.raises(ValueError, match="differ in length"):
        bogieopt.evaluate(dict(CANDS, cz=[1.0]), length=30)
    with pytest.raises(ValueError, match="--cy"):
        bogieopt.map(cy="1,2,x", speed=20, length=30)


def test_the_gil_is_released_while_the_kernel_runs():
    n = 64
    cands = {k: [v[0]] * n for k, v in CANDS.items()}
    cands["seed"] = list(range(n))
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=spin)
    t.start()
    t0 = time.time()
    bogieopt.evaluate(cands, length=200, threads=1)
    wall = time.time() - t0
    seen = count[0]
    stop.set()
    t.join()
    # The other thread ran throughout: about one increment per ms of the evaluation.
    assert wall > 0.2, wall
    assert seen > 0.25 * wall * 1000, (seen, wall)


def test_an_interrupt_stops_the_evaluation_between_blocks():
    n = 256
    cands = {k: [v[0]] * n for k, v in CANDS.items()}
    cands["seed"] = list(range(n))
    calls = []

    def progress(done, total):
        calls.append(done)
        raise KeyboardInterrupt

    t0 = time.time()
    with pytest.raises(KeyboardInterrupt):
        bogieopt.evaluate(cands, length=500, threads=1, block=8, progress=progress)
    # 256 candidates of 600 m take ~10 s here; the interrupt stops after the running block.
    assert time.time() - t0 < 5.0
    # The next call is not cancelled.
    assert bogieopt.evaluate({k: v[:1] for k, v in CANDS.items()}, length=30)["ok"].all()


def test_simulate_and_its_trace_agree_with_the_command(tmp_path):
    r = cli(["simulate", "--scenario", "P3", "--length", "40", "--json", "--trace", str(tmp_path / "t.csv")])
    assert r.returncode == 0, r.stderr
    ref = json.loads(r.stdout)
    got = bogieopt.simulate("P3", length=40, trace=True)
    for k in ["wear", "comfort", "safety"]:
        assert same_bits([got[k]], [ref[k]]), k
    header = (tmp_path / "t.csv").read_text().splitlines()[0].split(",")
    data = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)
    assert list(got["trace"]) == header
    assert same_bits(got["trace"]["y_m"], data[:, header.index("y_m")])


def test_simulate_runs_the_bogie_as_the_command_does(tmp_path):
    r = cli(["simulate", "--scenario", "P3", "--model", "bogie", "--length", "30", "--json"])
    assert r.returncode == 0, r.stderr
    ref = json.loads(r.stdout)
    got = bogieopt.simulate("P3", model="bogie", length=30)
    assert got["model"] == "bogie" and len(got["wheelsets"]) == 2 and "frame" in got
    for k in ["wear", "comfort", "safety"]:
        assert same_bits([got[k]], [ref[k]]), k
    # Gamma_w of the bogie is the sum of its wheelsets' parts.
    parts = [w["wear"] for w in got["wheelsets"]]
    assert abs(sum(parts) - got["wear"]) <= 1e-12 * got["wear"]


def test_map_and_montecarlo_agree_with_their_commands(tmp_path):
    args = dict(cy="1e3,1e5", speed="20", irregularity="low", length=30, run_in=10)
    r = cli(["map", "--cy", "1e3,1e5", "--speed", "20", "--irregularity", "low", "--length", "30", "--run-in", "10",
             "--output", str(tmp_path / "m.csv")])
    assert r.returncode == 0, r.stderr
    got = bogieopt.map(**args)
    lines = [l for l in (tmp_path / "m.csv").read_text().splitlines() if not l.startswith("#")]
    header = lines[0].split(",")
    ref = [float(l.split(",")[header.index("wear_N")]) for l in lines[1:]]
    assert same_bits(got["rows"]["wear_N"], ref)
    r = cli(["montecarlo", "--realisations", "6", "--length", "30", "--run-in", "10", "--speed", "25", "--json",
             "--output", str(tmp_path / "mc.csv")])
    assert r.returncode == 0, r.stderr
    got = bogieopt.montecarlo(realisations=6, length=30, run_in=10, speed=25)
    assert got["summary"] == json.loads(r.stdout)
    assert len(got["rows"]["wear_N"]) == 6


def _read(path):
    """A CSV file as a list of dicts (the command's own output, read without bogieopt)."""
    import csv as _csv
    with open(path, encoding="utf-8") as f:
        return list(_csv.DictReader(line for line in f if not line.startswith("#")))


def test_optimize_agrees_with_the_command(tmp_path):
    r = cli(["optimize", "--scenario", "P1", "--pop", "4", "--generations", "2", "--length", "30", "--run-in", "10",
             "--vmax", "30", "--out", str(tmp_path / "o")])
    assert r.returncode == 0, r.stderr
    ref = json.loads((tmp_path / "o" / "summary.json").read_text())["scenarios"][0]
    got = bogieopt.optimize("P1", pop=4, generations=2, length=30, run_in=10, vmax=30)
    assert same_bits(got.d_star, ref["d_star"])
    assert got.v_star == ref["v_max"]
    assert got.X.shape[1] == 3 and got.F.shape == got.X.shape and len(got.X) >= 1
    # The final population (pymoo's res.pop) and the history, as the command wrote them.
    pop = _read((tmp_path / "o" / "population.csv"))
    assert len(got.pop) == 4 and got.pop.X.shape == (4, 3)
    assert same_bits(got.pop.F[:, 0], [float(r["f_wear_N"]) for r in pop])
    assert got.pop.G_names == ["g_safety", "g_instability"] and got.pop.G.shape == (4, 2)
    assert got.G is not None and got.G.shape == (len(got.X), 2)
    assert all((g <= 0).all() for g, f in zip(got.G, got.feasible) if f), "a feasible design satisfies every g"
    hist = _read((tmp_path / "o" / "history.csv"))
    assert list(got.history["generation"]) == [int(r["generation"]) for r in hist]
    assert got.history["generation"][0] == 0 and got.history["evaluations"][0] == 4


def test_geometry_critical_speed_and_defaults():
    g = bogieopt.geometry(amplitudes=[0.003])
    assert g["conicity"]["method"] == "en15302" and 0.1 < g["conicity"]["tan_gamma_e"][0] < 0.3
    d = bogieopt.defaults()
    assert d["contact"]["mu"] == 0.15 and d["scenario"][0]["radius"] == float("inf")
    cs = bogieopt.critical_speed(method="grid", geometry="conicity", v_min=20, v_max=30, step=5, tolerance=5,
                                 settle=50, window=50)
    assert "critical_speed" in cs and "rows" in cs


def test_stability_agrees_with_its_command_and_refuses_bad_models():
    # The same JSON as the binary's, bit for bit, and the least damped mode as arrays.
    r = cli(["stability", "--model", "bogie", "--geometry", "conicity", "--speeds", "20,30,40", "--json"])
    assert r.returncode == 0, r.stderr
    ref = json.loads(r.stdout)
    got = bogieopt.stability(model="bogie", geometry="conicity", speeds=[20, 30, 40])
    assert same_bits(got["critical_speed"], ref["critical_speed"])
    assert got["speed"].tolist() == [20.0, 30.0, 40.0]
    assert [p["least_damped"]["damping_ratio"] for p in ref["points"]] == got["damping_ratio"].tolist()
    assert got["damping_ratio"][0] > 0 > got["damping_ratio"][-1]
    with pytest.raises(ValueError, match="--model"):
        bogieopt.stability(model="train")


def test_the_package_imports_without_a_gpu():
    env = dict(os.environ, VK_ICD_FILENAMES="/nonexistent.json", VK_DRIVER_FILES="/nonexistent.json")
    code = "import bogieopt; r = bogieopt.evaluate({'scenario':['P1'],'cx':[1e5],'cy':[1e3],'cz':[1e5],'speed':[30.0],'seed':[1]}, length=30); print(r['status'][0])"
    t0 = time.time()
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "ok"
    r = subprocess.run([sys.executable, "-X", "importtime", "-c", "import bogieopt"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_ctrl_c_raises_keyboard_interrupt_between_blocks():
    # A real SIGINT to a process whose main thread waits in evaluate: Python's handler runs
    # when the polling thread checks signals, the evaluation stops before its next block.
    import signal

    code = (
        "import bogieopt, time, sys, signal\n"
        # A shell that starts a job in the background (`cmd &` without job control) hands it
        # SIGINT ignored, and Python then installs no handler: restore Python's own.
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "n = 8192\n"
        "c = {'scenario': ['P1'] * n, 'cx': [1e5] * n, 'cy': [1e3] * n, 'cz': [1e5] * n,"
        " 'speed': [30.0] * n, 'seed': list(range(n))}\n"
        "print('start', flush=True)\n"
        "t0 = time.time()\n"
        "try:\n"
        "    bogieopt.evaluate(c, length=500, threads=1, block=8)\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after %.1f s' % (time.time() - t0))\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    # 8192 candidates of 600 m on one thread take far longer than the interrupt's delay on
    # any machine (512 ended before a 1.5 s interrupt on a Zen 4 EPYC); it lands within a block.
    assert out.startswith("interrupted after"), (out, err)
    assert float(out.split()[2]) < 10.0, out
