"""The loop from Python: measurements, compare, diagnose, recalibrate, synthesize and the ledger,
as the CLI's verbs (the same run pools: a comparison made from Python reuses the CLI's runs and
the other way round). Each verb returns a :class:`LoopResult` with the tables it wrote."""
import os

from . import _dibble
from .results import Table


class LoopResult:
    """`status` (the CLI's exit code: 0 fine, 3 the model is rejected by the data, ...), `log`
    (what the CLI prints), `dir` (where the tables are) and `tables` (name -> Table)."""

    def __init__(self, status, log, directory, names):
        self.status, self.log, self.dir = status, log, directory
        self.tables = {}
        for n in names:
            p = os.path.join(directory, n)
            if os.path.exists(p):
                self.tables[os.path.splitext(n)[0]] = Table(p)

    def __getitem__(self, name):
        return self.tables[name]

    def __repr__(self):
        return f"<dibble.loop.LoopResult status {self.status}: {', '.join(self.tables)} in {self.dir}>"


def _request(measurements="", model="", out="loop", beds="", ledger="", name="", sets=(), jobs=2, threads=1,
             **extra):
    r = _dibble._Request()
    r.measurements, r.model, r.out, r.beds, r.ledger, r.name = str(measurements), str(model or ""), str(out), \
        str(beds or ""), str(ledger or ""), str(name or "")
    r.sets, r.jobs, r.threads = list(sets), int(jobs), int(threads)
    for k, v in extra.items():
        if not hasattr(r, k):
            raise TypeError(f"unknown option {k!r}")
        setattr(r, k, list(v) if isinstance(v, (list, tuple)) else v)
    return r


def load_measurements(path):
    """A measurement file as a list of experiments (dicts with scalars and series); problems raise
    ScenarioError naming the file and line."""
    return _dibble._load_measurements(str(path))


def _find_dir(out, table):
    """The newest folder under `out` holding `table` (the verbs write into OUT/<model>/...)."""
    best, when = out, -1.0
    for root, _, files in os.walk(out):
        if table in files:
            t = os.path.getmtime(os.path.join(root, table))
            if t > when:
                best, when = root, t
    return best


def compare(measurements, model="", out="loop", **options):
    """Runs the model on every experiment of `measurements` and compares (compare.csv, overlay.csv)."""
    rc, log = _dibble._compare(_request(measurements, model, out, **options))
    return LoopResult(rc, log, _find_dir(str(out), "compare.csv"), ["compare.csv", "overlay.csv"])


def diagnose(measurements, model="", out="loop", **options):
    """Which effect or parameter the data ask for (diagnosis.csv, signatures.csv, remaining.csv)."""
    rc, log = _dibble._diagnose(_request(measurements, model, out, **options))
    return LoopResult(rc, log, _find_dir(str(out), "diagnosis.csv"), ["diagnosis.csv", "signatures.csv", "remaining.csv"])


def recalibrate(measurements, fits, model="", out="loop", name="", **options):
    """Fits the `fits` keys ("KEY=LOW:HIGH") to the data and verifies the fit (intervals.csv)."""
    rc, log = _dibble._recalibrate(_request(measurements, model, out, name=name, fits=list(fits), **options))
    return LoopResult(rc, log, _find_dir(str(out), "intervals.csv"), ["intervals.csv", "compare.csv"])


def synthesize(template, file, model="", out="loop", noise_seed=1, **options):
    """Measurements made by a model (a twin experiment) into `file`."""
    rc, log = _dibble._synthesize(_request(template, model, out, **options), str(file), int(noise_seed))
    return LoopResult(rc, log, os.path.dirname(os.path.abspath(str(file))), [])


def history(ledger):
    """The ledger: every model compared, with its error (models.csv, errors.csv)."""
    rc, log = _dibble._history(str(ledger))
    return LoopResult(rc, log, str(ledger), ["models.csv", "errors.csv"])
