"""bogieopt from Python: the batch evaluator, the studies and the optimiser of bogieopt
(primary-suspension dampers Cx, Cy, Cz of a bogie for minimum wheel-rail wear, after
Mousavi Bideleh & Berbyuk 2013), with NumPy arrays in and out.

Every function is a thin layer over the Rust library: the same parsers, defaults,
validation messages and numbers as the ``bogieopt`` command line (``evaluate`` gives the
bits of ``bogieopt batch``). SI units throughout: dampers N s/m, speeds m/s, lengths m,
wear number Gamma_w N, comfort Gamma_c m/s^2, safety Gamma_s N.

The kernel runs with the GIL released; Ctrl-C raises ``KeyboardInterrupt`` between
blocks; bad input raises ``ValueError`` with the command line's message (the field, the
value, what is allowed).
"""

from __future__ import annotations

import csv
import io
import json
import math
import numbers
import os
import sys
import tempfile
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native

__all__ = [
    "evaluate",
    "simulate",
    "map",
    "montecarlo",
    "critical_speed",
    "stability",
    "geometry",
    "optimize",
    "defaults",
    "OptimizeResult",
    "BATCH_OUTPUTS",
    "BOGIE_OUTPUTS",
]

__version__ = _native.version()

#: The output columns of ``evaluate`` (those of ``bogieopt batch``), in order.
BATCH_OUTPUTS = (
    "wear",
    "comfort",
    "safety",
    "safety_limit",
    "status",
    "ok",
    "max_lateral_displacement",
    "flange_contact_fraction",
    "peak_flange_force",
    "instability_rms",
    "instability_limit",
    "max_y_over_q",
    "nadal_limit",
    "wear_flange",
)

#: The bogie's per-body outputs of ``evaluate`` (with ``model="bogie"``; ``batch``'s extra
#: columns, with units there): each wheelset's (lead, trail) part of ``wear`` N, its
#: flange's part N and its ``safety`` N; each body's largest |y| m and mean yaw rad over
#: the window, relative to the track under it (a wheelset's mean angle of attack).
BOGIE_OUTPUTS = (
    "lead_wear",
    "trail_wear",
    "lead_wear_flange",
    "trail_wear_flange",
    "lead_safety",
    "trail_safety",
    "lead_max_y",
    "trail_max_y",
    "frame_max_y",
    "lead_mean_yaw",
    "trail_mean_yaw",
    "frame_mean_yaw",
)

Config = Union[None, str, os.PathLike, Mapping[str, Any]]


# ----------------------------------------------------------------------------- helpers

def _text(v: Any) -> str:
    """A value as the command line reads it (floats round-trip exactly)."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return repr(float(v))
    return str(v)


def _texts(col: np.ndarray) -> List[str]:
    """A column as text, vectorised by dtype (floats round-trip exactly)."""
    if col.dtype.kind == "f":
        return [repr(x) for x in col.astype(np.float64).tolist()]
    if col.dtype.kind in "iu":
        return [str(x) for x in col.tolist()]
    return [_text(v) for v in col.tolist()]


def _toml_value(v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise ValueError(f"config: {v!r} is not a TOML value (number, bool, string or list)")


def _toml(d: Mapping[str, Any]) -> str:
    """A parameter dict as TOML: tables of scalars, and ``scenario`` as a list of tables."""
    out: List[str] = []
    for table, body in d.items():
        if isinstance(body, Mapping):
            out.append(f"[{table}]")
            out.extend(f"{k} = {_toml_value(v)}" for k, v in body.items())
        elif isinstance(body, (list, tuple)) and all(isinstance(x, Mapping) for x in body):
            for item in body:
                out.append(f"[[{table}]]")
                out.extend(f"{k} = {_toml_value(v)}" for k, v in item.items())
        else:
            raise ValueError(f"config: `{table}` must be a table (a dict), e.g. {{'contact': {{'mu': 0.3}}}}")
        out.append("")
    return "\n".join(out)


class _Workdir:
    """A temporary folder for a command's files and the `--config` file."""

    def __init__(self) -> None:
        self._tmp = tempfile.TemporaryDirectory(prefix="bogieopt-py-")
        self.path = self._tmp.name

    def file(self, name: str) -> str:
        return os.path.join(self.path, name)

    def config(self, config: Config) -> List[str]:
        """`--config` arguments for a dict, a TOML string or a path."""
        if config is None:
            return []
        if isinstance(config, Mapping):
            text = _toml(config)
        elif isinstance(config, os.PathLike) or (isinstance(config, str) and "\n" not in config and "=" not in config):
            return ["--config", os.fspath(config)]
        elif isinstance(config, str):
            text = config
        else:
            raise ValueError(f"config: {type(config).__name__} is not allowed (a dict, a TOML string or a path)")
        p = self.file("config.toml")
        with open(p, "w", encoding="utf-8") as f:
            f.write(text)
        return ["--config", p]

    def __enter__(self) -> "_Workdir":
        return self

    def __exit__(self, *exc: Any) -> None:
        self._tmp.cleanup()


def _flags(options: Mapping[str, Any]) -> List[str]:
    """Keyword arguments as the command line's flags: ``run_in=10`` is ``--run-in 10``,
    lists are comma lists, ``True`` a bare flag, ``None`` and ``False`` left out."""
    argv: List[str] = []
    for k, v in options.items():
        if v is None or v is False:
            continue
        flag = "--" + k.replace("_", "-")
        if v is True:
            argv.append(flag)
        elif isinstance(v, (list, tuple, np.ndarray)):
            argv += [flag, ",".join(_text(x) for x in v)]
        else:
            argv += [flag, _text(v)]
    return argv


def _run(argv: List[str]) -> str:
    code, out, message = _native.run_cli(argv)
    if code != 0:
        msg = message[len("error: "):] if message.startswith("error: ") else message
        raise (ValueError if code == 2 else RuntimeError)(msg)
    return out


def _column(values: List[str]) -> Union[np.ndarray, List[str]]:
    try:
        return np.array([float(v) if v != "" else math.nan for v in values], dtype=np.float64)
    except ValueError:
        return values


def _read_csv(path: str) -> Dict[str, Union[np.ndarray, List[str]]]:
    """A CSV file (``#`` comment lines skipped) as a dict of columns: numbers as float64
    arrays, anything else as lists of str."""
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.reader(lines))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    return {name: _column([r[i] for r in body]) for i, name in enumerate(header)}


def _progress(progress: Union[bool, Callable[[int, int], Any]], what: str) -> Optional[Callable[[int, int], None]]:
    if not progress:
        return None
    if callable(progress):
        return progress
    try:
        from tqdm.auto import tqdm  # type: ignore

        bar = tqdm(total=1, unit=" steps", desc=what, unit_scale=True)

        def tick(done: int, total: int) -> None:
            bar.total = total
            bar.n = done
            bar.refresh()
            if done >= total:
                bar.close()

        return tick
    except ImportError:

        def line(done: int, total: int) -> None:
            sys.stderr.write(f"\r{what}: {100.0 * done / total:5.1f} % of {total} candidate-steps")
            if done >= total:
                sys.stderr.write("\n")
            sys.stderr.flush()

        return line


def _echo(candidates: Any, name: str, i: int, rows: List[List[str]]) -> Any:
    """The input column `name` as given (an array of its own dtype), else parsed from text."""
    if isinstance(candidates, Mapping) and name in candidates and not isinstance(candidates[name], str):
        return np.asarray(candidates[name])
    return _column([r[i] for r in rows])


def _table(candidates: Any) -> tuple:
    """(header, rows as text, pandas index or None) of a mapping of columns, a pandas
    DataFrame or a list of dicts."""
    index = None
    if hasattr(candidates, "to_dict") and hasattr(candidates, "columns"):  # pandas
        index = candidates.index
        candidates = {str(c): candidates[c].to_numpy() for c in candidates.columns}
    if isinstance(candidates, Mapping):
        header = [str(k) for k in candidates]
        cols = [np.asarray(candidates[k]).ravel() if not isinstance(candidates[k], str) else np.array([candidates[k]]) for k in candidates]
        lengths = {len(c) for c in cols}
        if len(lengths) > 1:
            n = {h: len(c) for h, c in zip(header, cols)}
            raise ValueError(f"candidates: the columns differ in length ({n}); every column needs one value per candidate")
        n = lengths.pop() if lengths else 0
        texts = [_texts(c) for c in cols]
        rows = [list(r) for r in zip(*texts)] if n else []
        return header, rows, index
    if isinstance(candidates, Sequence) and all(isinstance(r, Mapping) for r in candidates):
        header: List[str] = []
        for r in candidates:
            for k in r:
                if k not in header:
                    header.append(str(k))
        rows = []
        for i, r in enumerate(candidates):
            missing = [h for h in header if h not in r]
            if missing:
                raise ValueError(f"candidates[{i}]: lacks {', '.join(missing)} (every candidate needs the same keys)")
            rows.append([_text(r[h]) for h in header])
        return header, rows, index
    raise ValueError(
        f"candidates: {type(candidates).__name__} is not allowed (a mapping of column to array, "
        "a pandas DataFrame or a list of dicts with the batch columns scenario, cx, cy, cz, speed, seed)"
    )


# ----------------------------------------------------------------------------- API

def evaluate(
    candidates: Any,
    *,
    length: Optional[float] = None,
    backend: str = "simd",
    threads: Optional[int] = None,
    config: Config = None,
    progress: Union[bool, Callable[[int, int], Any]] = False,
    block: Optional[int] = 256,
    **options: Any,
) -> Any:
    """Evaluate candidates in one batch, as ``bogieopt batch`` does (the same bits).

    ``candidates``: a mapping of column name to array or list, a pandas DataFrame, or a
    list of dicts, with the ``batch`` columns ``scenario`` (P1..P5), ``cx``, ``cy``, ``cz``
    (N s/m per axle box), ``speed`` (m/s), ``seed`` (track irregularity seed), optional
    ``realisation`` and any dotted parameter such as ``contact.mu``.

    ``length``: evaluated track length after the run-in, m (default: the parameter file's,
    500 m). ``backend``: scalar, scalar-f32, simd, simd-f32 or gpu. ``threads``: worker
    threads (default: all cores). ``config``: a parameter dict, a TOML string or a path.
    ``progress``: True for a bar (tqdm if installed, else a line on stderr) or a callable
    ``f(done, total)`` in candidate-steps. ``block``: candidates per streamed block (Ctrl-C
    stops between blocks; the numbers do not depend on it). Other keywords are ``batch``'s
    flags: ``irregularity``, ``lateral_amplitude``, ``rails``, ``geometry``, ``model``
    (wheelset or bogie), ``dt``, ``grid``, ``bound``, ``run_in``, ``precision``, ``adapter``.

    Returns a dict of NumPy arrays in input order: the input columns and
    :data:`BATCH_OUTPUTS` (``wear`` N, ``comfort`` m/s^2, ``safety`` N, ``safety_limit``
    N, ``status`` str, ``ok`` bool, ``max_lateral_displacement`` m, …), with
    ``model="bogie"`` also :data:`BOGIE_OUTPUTS` (each body's numbers); a failed lane has
    NaN objectives and its reason in ``status``. A pandas DataFrame in gives a DataFrame out.
    """
    header, rows, index = _table(candidates)
    with _Workdir() as w:
        argv = w.config(config) + _flags(dict(length=length, backend=backend, threads=threads, **options))
        out = _native.evaluate(header, rows, argv, block, _progress(progress, "evaluate"))
    backend_name = out.pop("backend")
    result: Dict[str, Any] = {}
    for i, h in enumerate(header):
        result[h] = _echo(candidates, h, i, rows)
    result.update(out)
    if index is not None:  # a DataFrame came in: the same frame with the output columns
        df = candidates.copy()
        for k, v in out.items():
            df[k] = v
        df.attrs["backend"] = backend_name
        return df
    result["backend"] = backend_name
    return result


def simulate(
    scenario: str = "P1",
    damping: Optional[Sequence[float]] = None,
    speed: Optional[float] = None,
    seed: Optional[int] = None,
    *,
    trace: bool = False,
    config: Config = None,
    **options: Any,
) -> Dict[str, Any]:
    """One run, as ``bogieopt simulate --json``: the objectives (``wear`` N, ``comfort``
    m/s^2, ``safety`` N, …) as a dict. ``damping``: (Cx, Cy, Cz) N s/m (default the
    paper's 1e5, 1e3, 1e5). ``speed`` m/s (default the scenario's). With ``trace=True``
    the dict has ``trace``: the time histories at the record interval as NumPy arrays
    (``t_s``, ``y_m``, ``psi_rad``, creepages, contact forces, wear number, …; names
    carry their units). ``model="bogie"`` runs the bogie (two wheelsets in a free frame):
    the dict then has ``wheelsets`` (leading first) and ``frame``, each with the mean and
    largest |y| (m) and yaw (rad), a wheelset's Γw part and Γs, and the trace has the
    ``trail_*`` and ``frame_*`` columns. Other keywords are ``simulate``'s flags
    (``length``, ``irregularity``, ``geometry``, ``model``, ``backend``, …)."""
    with _Workdir() as w:
        argv = ["simulate", "--json", "--scenario", scenario] + w.config(config)
        argv += _flags(dict(damping=damping, speed=speed, seed=seed, **options))
        if trace:
            argv += ["--trace", w.file("trace.csv")]
        result = json.loads(_run(argv))
        if trace:
            result["trace"] = _read_csv(w.file("trace.csv"))
    return result


def map(*, config: Config = None, **options: Any) -> Dict[str, Any]:  # noqa: A001 (the command's name)
    """A full-factorial damper map, as ``bogieopt map`` (the paper's Figure 2 by default).
    Keywords are ``map``'s flags: ``cx``, ``cy``, ``cz`` (lists or ranges ``"0:5e5:11"``,
    N s/m), ``speed`` (m/s), ``irregularity``, ``lateral_amplitude``, ``scenario``,
    ``seed``, ``length``, ``backend``, ``plots`` (a folder for the charts), …. Returns
    ``{"rows": {column: array}, "summary": dict}``."""
    with _Workdir() as w:
        argv = ["map", "--json", "--output", w.file("map.csv")] + w.config(config) + _flags(options)
        out = _run(argv)
        rows = _read_csv(w.file("map.csv"))
    return {"rows": rows, "summary": _json_or_text(out)}


def montecarlo(*, config: Config = None, **options: Any) -> Dict[str, Any]:
    """Distributions of Gamma_w, Gamma_c, Gamma_s over track realisations of one design, as
    ``bogieopt montecarlo``: keywords ``scenario``, ``damping`` (Cx, Cy, Cz N s/m),
    ``speed`` m/s, ``realisations``, ``seed``, ``length``, ``backend``, ``plots``, ….
    Returns ``{"rows": {column: array} (one per realisation), "summary": dict}`` (means,
    confidence intervals, percentiles)."""
    with _Workdir() as w:
        argv = ["montecarlo", "--json", "--output", w.file("mc.csv")] + w.config(config) + _flags(options)
        out = _run(argv)
        rows = _read_csv(w.file("mc.csv"))
    return {"rows": rows, "summary": _json_or_text(out)}


def critical_speed(*, config: Config = None, **options: Any) -> Dict[str, Any]:
    """Nonlinear critical speed (hunting) of a laterally disturbed wheelset on ideal track,
    as ``bogieopt critical-speed``: keywords ``method`` (ramp or grid), ``damping``,
    ``geometry``, ``disturbance`` m, ``v_min``/``v_max``/``step`` m/s, ``threshold`` m, ….
    Returns the command's JSON summary as a dict, with ``rows``: its CSV (per speed or per
    ramp sample) as arrays."""
    with _Workdir() as w:
        argv = ["critical-speed", "--json", "--output", w.file("cs.csv")] + w.config(config) + _flags(options)
        result = _json_or_text(_run(argv))
        if isinstance(result, dict) and os.path.exists(w.file("cs.csv")):
            result["rows"] = _read_csv(w.file("cs.csv"))
    return result


def stability(
    scenario: str = "P1",
    *,
    model: str = "wheelset",
    geometry: str = "profile",
    speeds: Union[str, Sequence[float]] = "lin:10:100:91",
    damping: Optional[Sequence[float]] = None,
    creep: str = "fastsim",
    config: Config = None,
) -> Dict[str, Any]:
    """Linear stability on ideal track against speed, as ``bogieopt stability --json``:
    the model (``wheelset`` or ``bogie``) linearised about its equilibrium, its
    eigenvalues, the least damped mode's damping ratio and frequency, and the linear
    critical speed (m/s; None when stable over ``speeds``, m/s, ascending). ``damping`` is
    (Cx, Cy, Cz) per axle box, N s/m; ``creep`` fastsim (the model's) or linear (Kalker's
    linear theory without spin). Returns the command's JSON as a dict, with arrays
    ``speed``, ``damping_ratio`` and ``frequency_hz`` (Hz) of the least damped mode per
    speed."""
    with _Workdir() as w:
        opts = dict(scenario=scenario, model=model, geometry=geometry, speeds=speeds, damping=damping, creep=creep)
        result = json.loads(_run(["stability", "--json"] + w.config(config) + _flags(opts)))
    pts = result["points"]
    result["speed"] = np.array([p["speed"] for p in pts], dtype=np.float64)
    result["damping_ratio"] = np.array([p["least_damped"]["damping_ratio"] for p in pts], dtype=np.float64)
    result["frequency_hz"] = np.array([p["least_damped"]["frequency_hz"] for p in pts], dtype=np.float64)
    return result


def geometry(
    shift: float = 0.0,
    *,
    conicity: bool = True,
    amplitudes: Optional[Sequence[float]] = None,
    **options: Any,
) -> Dict[str, Any]:
    """Rigid wheel-rail contact geometry and equivalent conicity, as ``bogieopt geometry
    --json``: the contact points at lateral shift ``shift`` (m), and with ``conicity``
    (default) tan gamma_e against amplitude (m; default 0.5 to 7.5 mm) by EN 15302's method.
    Keywords are ``geometry``'s flags: ``wheel``, ``rail``, ``wheel_left``,
    ``wheel_right`` (files), ``radius_left``/``radius_right`` m, ``gauge`` m,
    ``method`` (en15302, harmonic), ``delta_r`` (standard, rolled), …. The conicity
    curve's ``points`` come back also as arrays ``amplitude`` and ``tan_gamma_e``."""
    argv = ["geometry", "--json"] + _flags(dict(shift=shift, conicity=conicity, amplitudes=amplitudes, **options))
    result = json.loads(_run(argv))
    c = result.get("conicity")
    if c:
        pts = c["points"]
        c["amplitude"] = np.array([p["amplitude"] for p in pts], dtype=np.float64)
        c["tan_gamma_e"] = np.array(
            [p["tan_gamma_e"] if p["tan_gamma_e"] is not None else math.nan for p in pts], dtype=np.float64
        )
    return result


class Population:
    """The optimiser's final population at V*, as it holds it (pymoo's ``res.pop``):
    ``X`` (dampers Cx, Cy, Cz, N s/m), ``F`` (the objectives it minimised: Gamma_w N, and
    with ``objectives="wear,comfort,safety"`` Gamma_c m/s^2 and Gamma_s N), ``G`` (the
    constraints, satisfied where <= 0, each normalised by its threshold; columns
    ``G_names``: ``g_wear`` and ``g_comfort`` where a maximum was given, ``g_safety``,
    ``g_instability``), ``rank`` (0: the front) and ``failed`` (why a run failed, or "")."""

    def __init__(self, table: Dict[str, Any]) -> None:
        cols = list(table)
        n = len(table.get("rank", []))
        take = lambda names: np.column_stack([np.asarray(table[c], dtype=np.float64) for c in names]) if n and names else np.zeros((n, len(names)))  # noqa: E731
        self.F_names = [c for c in cols if c.startswith("f_")]
        self.G_names = [c for c in cols if c.startswith("g_")]
        self.X = take(["cx_N_s_m", "cy_N_s_m", "cz_N_s_m"])
        self.F = take(self.F_names)
        self.G = take(self.G_names)
        self.rank = np.asarray(table.get("rank", []), dtype=np.int64)
        self.failed = [str(v) for v in table.get("failed", [])]

    def __len__(self) -> int:
        return len(self.X)


class OptimizeResult:
    """The result of :func:`optimize`, in the spirit of pymoo's: ``X`` (front dampers,
    N s/m, one row per design: Cx, Cy, Cz), ``F`` (their objectives: Gamma_w N,
    Gamma_c m/s^2, Gamma_s N), ``G`` (their constraint values, <= 0 satisfied, as in
    ``pop.G``), ``feasible`` (bool per row), ``pop`` (the final :class:`Population`),
    ``d_star`` (the chosen design), ``v_star`` (the highest admissible speed found, m/s),
    ``table4`` (the Table 4 row as a dict), ``summary`` (the run's summary.json) and
    ``history`` (one entry per generation of every speed tried, as arrays: ``speed_m_s``,
    ``generation``, ``evaluations``, ``feasible``, ``population``, ``best_wear_N``,
    ``hypervolume``)."""

    def __init__(
        self,
        scenario: str,
        summary: Dict[str, Any],
        front: Dict[str, Any],
        table4: str,
        population: Optional[Dict[str, Any]] = None,
        history: Optional[Dict[str, Any]] = None,
    ) -> None:
        self.scenario = scenario
        self.summary = summary
        row = next((s for s in summary.get("scenarios", []) if s.get("scenario") == scenario), None)
        if row is None:
            raise RuntimeError(f"optimize: no result for {scenario} in summary.json")
        self.table4 = row
        self.d_star = np.array(row["d_star"], dtype=np.float64) if row.get("d_star") is not None else None
        self.v_star = row.get("v_max")
        sel = [i for i, s in enumerate(front.get("scenario", [])) if s == scenario]
        col = lambda name: np.asarray(front[name])[sel] if name in front else np.array([])  # noqa: E731
        self.X = np.column_stack([col("cx_N_s_m"), col("cy_N_s_m"), col("cz_N_s_m")]) if sel else np.zeros((0, 3))
        self.F = np.column_stack([col("wear_N"), col("comfort_m_s2"), col("safety_N")]) if sel else np.zeros((0, 3))
        self.feasible = np.array([str(v) == "true" for v in np.asarray(front.get("feasible", []))[sel]], dtype=bool)
        pop = population or {}
        mine = [i for i, sc in enumerate(pop.get("scenario", [])) if sc == scenario]
        self.pop = Population({k: [v[i] for i in mine] for k, v in pop.items()})
        # The front's constraints: the rank-0 members of the population, in the front's order.
        first = self.pop.rank == 0
        self.G = self.pop.G[first] if first.sum() == len(self.X) else None
        hist = history or {}
        rows = [i for i, sc in enumerate(hist.get("scenario", [])) if sc == scenario]
        self.history = {k: np.asarray(v)[rows] for k, v in hist.items() if k != "scenario"}
        self.table4_markdown = table4

    def __repr__(self) -> str:
        return f"OptimizeResult(scenario={self.scenario!r}, v_star={self.v_star}, d_star={self.d_star}, front={len(self.X)})"


def optimize(
    scenario: str = "P1",
    pop: int = 20,
    generations: int = 30,
    *,
    config: Config = None,
    out: Optional[str] = None,
    **options: Any,
) -> OptimizeResult:
    """The multi-objective GA and speed search for one scenario, as ``bogieopt optimize``:
    ``pop`` and ``generations`` of NSGA-II (``algorithm="gamultiobj"`` for MATLAB's), the
    speed search (``vmax``, ``dv`` m/s), constraints (``comfort_max`` m/s^2,
    ``safety_max`` N), ``seed``, ``length``, ``backend``, …. ``out``: a folder to keep the
    command's files in (default a temporary one). Returns an :class:`OptimizeResult`."""
    with _Workdir() as w:
        folder = out or w.file("out")
        argv = ["optimize", "--scenario", scenario, "--pop", str(pop), "--generations", str(generations), "--out", folder]
        argv += w.config(config) + _flags(options)
        _run(argv)
        with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
        front = _read_csv(os.path.join(folder, "front.csv"))
        t4 = os.path.join(folder, "table4.md")
        table4 = open(t4, encoding="utf-8").read() if os.path.exists(t4) else ""
        population = _read_csv(os.path.join(folder, "population.csv"))
        history = _read_csv(os.path.join(folder, "history.csv"))
    return OptimizeResult(scenario, summary, front, table4, population, history)


def defaults() -> Dict[str, Any]:
    """The embedded parameter file (paper Tables 1 and 3 and the modelling choices) as a
    dict, the template for ``config=``."""
    try:
        import tomllib  # Python 3.11+
    except ImportError:  # pragma: no cover
        import tomli as tomllib  # type: ignore
    return tomllib.loads(_native.defaults_toml())


def _json_or_text(out: str) -> Any:
    try:
        return json.loads(out)
    except ValueError:
        return out
