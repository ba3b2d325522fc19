"""dibble: DEM soil and rotary duckbill planter simulation, from Python.

    import dibble
    sc = dibble.Scenario.builtin("settle")            # or dibble.Scenario("my.toml")
    sc["run.end_time"] = 0.05                          # validated as `--set` is
    run = dibble.Run(sc, out="out/settle")             # results.h5 as `dibble run` writes it
    run.run(until=0.02, progress=lambda p: print(p["time"]))
    x = run.particles["position"]                      # NumPy view, no copy
    run.run()                                          # to run.end_time, then finished
    res = dibble.Results("out/settle/results.h5")
    res.series("kinetic_energy").to_pandas()

Import with Debian's /usr/bin/python3 and PYTHONPATH=<build>/python (the README says how).
"""
import json as _json

from . import _dibble
from ._dibble import ScenarioError, builtin_scenarios, scenario_reference
from .results import Results, Series, Table, read_table
from . import loop

__all__ = ["Scenario", "Run", "Results", "Series", "Table", "ScenarioError", "builtin_scenarios",
           "scenario_reference", "loop", "read_table", "toml_value"]

cli_path = _dibble.cli_path  # the dibble CLI the loop's campaigns launch


def toml_value(value):
    """A Python value as a TOML literal (what `--set key=VALUE` takes)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return _json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if hasattr(value, "tolist"):  # NumPy arrays and scalars
        return toml_value(value.tolist())
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as a TOML value")


class Scenario:
    """A scenario: a file, a built-in (``Scenario.builtin("planting")``) or TOML text.

    Keys are read and set by their ``--set`` names: ``"run.end_time"``, ``"factories.soil.count"``,
    ``"pairs.soil-steel.rolling_friction"``. Every set re-validates the whole scenario with the
    CLI's checks; a problem raises :class:`ScenarioError` (``.file``, ``.line``, ``.key``,
    ``.problems``) and leaves the scenario as it was.
    """

    def __init__(self, path=None, overrides=(), *, _impl=None, _text=None, _base_dir="."):
        self._text, self._base_dir = _text, _base_dir  # the origin of a from_text scenario
        if _impl is not None:
            self._s = _impl
        else:
            if path is None:
                raise TypeError("Scenario(path): give a scenario file, or use Scenario.builtin / Scenario.from_text")
            self._s = _dibble._Scenario.load(str(path), list(overrides))

    @classmethod
    def builtin(cls, name, overrides=()):
        """A built-in scenario by name (``dibble.builtin_scenarios()`` lists them)."""
        return cls(_impl=_dibble._Scenario.load("builtin:" + name, list(overrides)))

    @classmethod
    def from_text(cls, text, source="<python>", base_dir=".", overrides=()):
        """A scenario from TOML text; `source` names it in error messages, meshes resolve from `base_dir`."""
        return cls(_impl=_dibble._Scenario.load_text(text, source, str(base_dir), list(overrides)), _text=text,
                   _base_dir=str(base_dir))

    def get(self, key, default=None):
        """The value of a key (a section or entry gives a dict), or `default` when absent."""
        try:
            return self[key]
        except KeyError:
            return default

    def __getitem__(self, key):
        return _json.loads(self._s.get_json(key))["v"]

    def __setitem__(self, key, value):
        self.set(key, value)

    def set(self, key, value):
        """Sets `key` to `value` (a Python value, written as TOML) with the CLI's validation."""
        self._s.set(f"{key}={toml_value(value)}")
        return self

    def copy(self):
        """An independent copy (the same origin and overrides)."""
        if self._text is not None:
            impl = _dibble._Scenario.load_text(self._text, self._s.source, self._base_dir, list(self._s.overrides))
        else:
            impl = _dibble._Scenario.load(self._s.source, list(self._s.overrides))
        return Scenario(_impl=impl, _text=self._text, _base_dir=self._base_dir)

    def check(self):
        """The CLI's `dibble check`: counts, the time step report and the contact model, as a dict."""
        return self._s.check()

    def to_toml(self):
        """The effective scenario (overrides applied) as TOML text: what results files record."""
        return self._s.text

    def write(self, path):
        """Writes the effective scenario as a TOML file that `dibble run` and `Scenario(path)` read."""
        with open(path, "w") as f:
            f.write(self.to_toml())
        return path

    name = property(lambda self: self._s.name)
    source = property(lambda self: self._s.source)
    overrides = property(lambda self: list(self._s.overrides))
    notes = property(lambda self: list(self._s.notes))
    end_time = property(lambda self: self._s.end_time)

    def __repr__(self):
        return f"<dibble.Scenario {self.name!r} from {self.source} with {len(self.overrides)} override(s)>"


class Run:
    """A run of a scenario: ``Run(scenario, threads=1, out=None, from_checkpoint=None)``.

    With `out` it writes what ``dibble run --out`` writes there (results.h5 + .xdmf, checkpoints,
    summary.txt, metrics.csv for planting runs). ``run(until=t)`` advances to time t and can be
    called again; ``run()`` goes to run.end_time and finishes. Between calls, read
    ``particles`` (NumPy views into the solver's arrays: valid until the next ``run`` call, which
    may re-order or add particles; call ``particles_moved()`` after editing positions), the mesh
    bodies (``body(name)``), or drive an External body (``set_body_state``).
    """

    def __init__(self, scenario, threads=1, out=None, from_checkpoint=None, verbose=False):
        if isinstance(scenario, str):
            scenario = Scenario(scenario)
        self.scenario = scenario
        self.verbose = verbose
        self._r = _dibble._Run(scenario._s, int(threads), None if out is None else str(out),
                               None if from_checkpoint is None else str(from_checkpoint))
        self._emit()

    def _emit(self):
        text = self._r.take_log()
        if self.verbose and text:
            print(text, end="", flush=True)
        return text

    def run(self, until=None, progress=None, every=100):
        """Advances to `until` [s] (default: run.end_time, and then finishes the run).

        `progress(p)` is called every `every` steps with a dict (step, total, time, particles,
        steps_per_second, eta_seconds); returning False stops the run (it then finishes as
        interrupted: last frame, checkpoint, summary). Ctrl-C stops it likewise and raises
        KeyboardInterrupt. Returns the run's state (a dict)."""
        if self._r.state()["finished"]:
            raise RuntimeError("this run has finished; start a new Run (from_checkpoint= continues one)")
        target = self._r.end_time if until is None else float(until)

        def cb(p):
            self._emit()
            r = progress(p)
            return r is not False

        try:
            more = self._r.advance(target, cb if progress else None, int(every))
        finally:
            self._emit()
        if until is None or not more:
            if not more or target >= self._r.end_time:
                return self.finish()
        return self._r.state()

    def finish(self):
        """Ends the run (final frame, checkpoint.h5 in `out`, summary); returns its state with the summary."""
        s = self._r.finish()
        self._emit()
        return s

    state = property(lambda self: self._r.state())
    time = property(lambda self: self._r.time)
    dt = property(lambda self: self._r.dt)
    end_time = property(lambda self: self._r.end_time)
    results_path = property(lambda self: self._r.results_path)
    model = property(lambda self: self._r.model)
    notes = property(lambda self: list(self._r.notes))
    log = property(lambda self: self._emit())

    @property
    def particles(self):
        """Dict of NumPy views: position, velocity, angular_velocity, force, torque, external_force
        (N x 3), radius, mass, id, material (N). Slots are re-ordered by spatial sorting: `id` is
        the stable identity."""
        return self._r.particle_arrays()

    def particles_moved(self):
        """Call after editing positions or radii in place: the neighbour list is rebuilt."""
        self._r.particles_moved()

    def bodies(self):
        return self._r.bodies()

    def body(self, name):
        """A mesh body's pose (position, orientation w x y z), velocities and load of the last step (force, torque)."""
        return self._r.body(name)

    def set_body_state(self, name, position, orientation=(1, 0, 0, 0), velocity=(0, 0, 0), angular_velocity=(0, 0, 0)):
        """Sets an External body's pose and velocity (world frame) now; until the next set the pose
        moves on with these velocities. Call it every coupling interval from your controller."""
        self._r.set_body_state(name, list(map(float, position)), list(map(float, orientation)),
                               list(map(float, velocity)), list(map(float, angular_velocity)))

    def save_checkpoint(self, path):
        """Writes a checkpoint (``Run(..., from_checkpoint=path)`` and ``dibble run --from`` continue it)."""
        self._r.save_checkpoint(str(path))
        return path

    def __repr__(self):
        s = self._r.state()
        return f"<dibble.Run {self.scenario.name!r} t = {s['time']:.6g} / {s['end_time']:.6g} s, {s['particles']} particles>"
