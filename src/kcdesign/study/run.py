"""Run a study on Dask distributed: every variant one complete design run, nothing lost.

Layout of the study folder OUT::

    OUT/study.json            the plan: base spec, varied keys, every variant's values
    OUT/variants/<id>/        one variant, moved into place atomically when it finishes:
        row.json              its row of the study table (status, exit status, reason, figures)
        result.json, spec.toml, report.html, figures/ …   its design run's outputs
    OUT/study.csv, study.parquet, study.html
    OUT/.lock                 held while a study runs in OUT

A variant's folder exists only once it is complete, so ``--resume`` runs exactly the variants
without one. The tasks run wherever the scheduler puts them; the results come back to this
process, which alone writes OUT (so remote workers need no shared file system).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kcdesign.errors import InputError, MissingDependency
from kcdesign.study import _pipeline as pipe
from kcdesign.study.grid import Vary, apply_values, variant_values
from kcdesign.study.table import _atomic_write, columns_of, make_row, write_csv, write_parquet

STUDY_FILE = "study.json"
STUDY_FORMAT = 1
#: How long to wait for a scheduler given by address before giving up, s.
DEFAULT_CONNECT_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class Variant:
    """One point of the study: its folder name, the varied keys' values, its validated spec."""

    index: int
    id: str
    values: dict[str, Any]
    spec: Any  # DesignSpec

    @property
    def label(self) -> str:
        return ", ".join(f"{k} = {v}" for k, v in self.values.items()) or "base spec"


@dataclass(frozen=True)
class StudyPlan:
    """A validated study: the base spec, what varies, and every variant."""

    base: pipe.BaseSpec
    varies: tuple[Vary, ...]
    zip: bool
    variants: tuple[Variant, ...]
    title: str = ""

    @property
    def keys(self) -> list[str]:
        return [v.key for v in self.varies]

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": STUDY_FORMAT,
            "title": self.title,
            "varies": [v.to_dict() for v in self.varies],
            "zip": self.zip,
            "base_spec": self.base.raw,
            "variants": [{"id": v.id, "values": v.values} for v in self.variants],
        }

    @property
    def fingerprint(self) -> str:
        """Equal for two plans that run the same variants on the same base spec."""
        d = self.to_dict()
        d.pop("title")
        blob = json.dumps(d, sort_keys=True, default=str)
        return hashlib.sha1(blob.encode()).hexdigest()[:12]


def plan_study(
    base: pipe.BaseSpec, varies: Sequence[Vary], *, zip_: bool = False, title: str = ""
) -> StudyPlan:
    """Expand and validate every variant before anything runs.

    Each varied value is first checked alone (so a message names the key and value at fault,
    with the spec loader's nearest-key suggestion), then every variant's whole spec.

    Raises
    ------
    InputError
        An unknown key, a value of the wrong type or out of the spec's range, duplicate keys,
        ``zip_`` with lists of unequal length.
    """
    for v in varies:
        for value in v.values:
            pipe.build_spec(
                base, apply_values(base.raw, {v.key: value}), what=f"--vary {v.key}={value!r}"
            )
    combos = variant_values(varies, zip_=zip_)
    width = max(4, len(str(len(combos) - 1)))
    variants = []
    for i, values in enumerate(combos):
        raw = apply_values(base.raw, values)
        label = ", ".join(f"{k} = {x}" for k, x in values.items())
        if label:
            raw["title"] = f"{base.raw.get('title') or 'design'} — {label}"
        spec = pipe.build_spec(base, raw, what=f"variant {i} ({label})")
        variants.append(Variant(i, f"{i:0{width}d}", dict(values), spec))
    return StudyPlan(base, tuple(varies), zip_, tuple(variants), title or base.raw.get("title", ""))


# --- the study folder -------------------------------------------------------------------------


class StudyFolder:
    """The output folder OUT of a study; ``lock()`` holds it for one running study."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    @property
    def variants_dir(self) -> Path:
        return self.path / "variants"

    def check(self, plan: StudyPlan, *, resume: bool, force: bool) -> None:
        """Refuse an OUT that cannot take this study, before anything is written.

        Raises
        ------
        InputError
            OUT is a file; non-empty without ``resume`` or ``force``; ``resume`` of a folder
            that holds another study (or none).
        """
        out = self.path
        if out.exists() and not out.is_dir():
            raise InputError(f"-o {out}: exists and is not a folder; choose another folder")
        nonempty = out.is_dir() and any(out.iterdir())
        if resume:
            f = out / STUDY_FILE
            if not f.is_file():
                raise InputError(f"--resume: {out} holds no study ({STUDY_FILE} missing)")
            try:
                old = json.loads(f.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise InputError(f"--resume: {f} cannot be read: {exc}") from None
            if old.get("fingerprint") != plan.fingerprint:
                raise InputError(
                    f"--resume: {out} holds a different study (other base spec or varied "
                    "values); give the same spec and --vary, or another -o"
                )
        elif nonempty and not force:
            raise InputError(
                f"-o {out}: folder exists and is not empty; give --resume to finish the study "
                "in it, --force to replace it, or choose another folder"
            )

    @contextlib.contextmanager
    def lock(self):
        """Hold ``OUT/.lock`` (with this process's id) while the study runs.

        Raises
        ------
        InputError
            Another live process holds the lock.
        """
        self.path.mkdir(parents=True, exist_ok=True)
        lock = self.path / ".lock"
        for _ in range(2):
            try:
                fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(lock.read_text().strip() or 0)
                except (OSError, ValueError):
                    pid = 0
                if pid and _alive(pid):
                    raise InputError(
                        f"-o {self.path}: another study (process {pid}) is running in it"
                    ) from None
                lock.unlink(missing_ok=True)  # stale: its process is gone
                continue
            with os.fdopen(fd, "w") as f:
                f.write(str(os.getpid()))
            break
        try:
            yield self
        finally:
            lock.unlink(missing_ok=True)

    def start(self, plan: StudyPlan, *, resume: bool, force: bool) -> None:
        """Clear OUT for a fresh study (``force``) or tidy it for ``resume``; write the plan."""
        if not resume and force:
            for p in self.path.iterdir():
                if p.name == ".lock":
                    continue
                if p.is_dir() and not p.is_symlink():
                    shutil.rmtree(p)
                else:
                    p.unlink()
        self.variants_dir.mkdir(exist_ok=True)
        for p in self.variants_dir.glob(".partial-*"):  # a variant being written when stopped
            shutil.rmtree(p, ignore_errors=True)
        d = plan.to_dict() | {"fingerprint": plan.fingerprint}
        _atomic_write(
            self.path / STUDY_FILE, (json.dumps(d, indent=2, default=str) + "\n").encode()
        )

    def finished(self) -> dict[str, dict[str, Any]]:
        """The rows of the variants already written, by variant id."""
        rows = {}
        if not self.variants_dir.is_dir():
            return rows
        for d in sorted(self.variants_dir.iterdir()):
            f = d / "row.json"
            if d.name.startswith(".") or not f.is_file():
                continue
            rows[d.name] = json.loads(f.read_text(encoding="utf-8"))
        return rows

    def write_variant(self, variant_id: str, row: Mapping[str, Any], files: Mapping[str, bytes]):
        """Write one variant's folder: everything into a hidden folder, then one rename."""
        tmp = Path(tempfile.mkdtemp(prefix=f".partial-{variant_id}-", dir=self.variants_dir))
        try:
            for rel, data in files.items():
                p = tmp / rel
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_bytes(data)
            (tmp / "row.json").write_text(json.dumps(row, indent=2) + "\n", encoding="utf-8")
            tmp.chmod(0o755)
            final = self.variants_dir / variant_id
            if final.exists():
                shutil.rmtree(final)
            os.replace(tmp, final)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# --- the Dask side ----------------------------------------------------------------------------


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MissingDependency(
            "kcdesign study runs on Dask distributed: pip install 'kcdesign[study]'"
        ) from None
    return distributed


@dataclass
class Connection:
    """A Dask client and, when this process started it, its LocalCluster."""

    client: Any
    cluster: Any = None
    address: str = ""
    dashboard: str = ""

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.client.close()
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close()


def connect(
    scheduler: str | None = None,
    *,
    workers: int | None = None,
    timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S,
) -> Connection:
    """A client on the scheduler at ``scheduler`` (``tcp://host:8786``), or on a new
    LocalCluster of ``workers`` processes (default one per core) bound to 127.0.0.1.

    Raises
    ------
    InputError
        No scheduler answered at ``scheduler`` within ``timeout_s``; ``workers`` < 1.
    MissingDependency
        Dask distributed is not installed.
    """
    distributed = _distributed()
    if scheduler:
        try:
            client = distributed.Client(scheduler, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(
                f"--scheduler {scheduler}: no Dask scheduler answered within {timeout_s:g} s "
                f"({type(exc).__name__}); start one (dask scheduler) or check the address"
            ) from None
        return Connection(client, None, scheduler, _dashboard(client))
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise InputError(f"--workers must be at least 1, got {n}")
    threads = max(1, (os.cpu_count() or 1) // n)
    with _environment_kept():
        cluster = distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",  # None means :8787 on every interface
            worker_dashboard_address=None,
            env={"NUMBA_NUM_THREADS": str(threads), "OMP_NUM_THREADS": str(threads)},
        )
    client = distributed.Client(cluster)
    return Connection(client, cluster, cluster.scheduler_address, _dashboard(client))


#: What Dask's nanny writes into this process's environment to hand to the workers it spawns
#: (its ``pre-spawn-environ`` and the ``env`` above), and leaves there.
_WORKER_ENVIRONMENT = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
    "MALLOC_TRIM_THRESHOLD_",
)


@contextlib.contextmanager
def _environment_kept():
    """Give this process its environment back after starting a LocalCluster.

    distributed 2024-2025's nanny sets the workers' variables (OMP_NUM_THREADS=1 and the like)
    in ``os.environ`` of the process that starts them and does not restore them, so a study run
    from Python changed what every later subprocess of the caller inherits (and what a test
    reading the environment believes this process's BLAS runs on). Each spawn sets them again,
    so a worker restarted later still gets its own.
    """
    saved = {k: os.environ.get(k) for k in _WORKER_ENVIRONMENT}
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _dashboard(client: Any) -> str:
    """The dashboard's link when the scheduler serves one (it needs bokeh), else ""."""
    try:
        if "dashboard" not in client.scheduler_info().get("services", {}):
            return ""
        return str(client.dashboard_link or "")
    except Exception:  # an old or unusual scheduler: no link rather than no study
        return ""


#: Geometries unpickled on this worker, by geometry key (a few; most studies have one).
_GEOMETRIES: dict[str, Any] = {}
_MAX_GEOMETRIES = 4


def _geometry_task(spec: Any, key: str) -> tuple[str, int, str, bytes]:
    """Stages 1–2 once per distinct geometry, pickled at once.

    Returned as bytes pickled before any design run touched it: a trimesh mesh pickled after
    a run carries its cached r-tree, which unpickles empty and breaks the next run's
    closest-point queries. An error travels as a value (status, exit status, reason): the
    variants that need the geometry become rows with its reason.
    """
    import pickle

    try:
        return ("ok", 0, key, pickle.dumps(pipe.prepare_geometry(spec)))
    except InputError as exc:
        return ("input error", 2, str(exc), b"")
    except Exception as exc:
        return ("internal error", 1, f"{type(exc).__name__}: {exc}", b"")


def _geometry(payload: tuple[str, int, str, bytes]) -> Any:
    """The geometry of a payload, unpickled once per worker process."""
    import pickle

    key = payload[2]
    if key not in _GEOMETRIES:
        while len(_GEOMETRIES) >= _MAX_GEOMETRIES:
            _GEOMETRIES.pop(next(iter(_GEOMETRIES)))
        _GEOMETRIES[key] = pickle.loads(payload[3])
    return _GEOMETRIES[key]


def _variant_task(spec: Any, payload: tuple[str, int, str, bytes], reports: bool):
    """One variant's design run on a worker."""
    status, code, reason, _ = payload
    if code != 0:
        files = {"spec.toml": pipe.spec_text(spec).encode()}
        return pipe.RunOutcome(code, status, reason, None, files, 0.0)
    # a mass sweep shares one geometry: the variant's own mass is set on it here (None: the
    # part's warnings were not as expected, and the run prepares its geometry itself)
    return pipe.run_one(spec, pipe.with_part_mass(_geometry(payload), spec), reports=reports)


# --- the study ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyResult:
    """What a study run did: its folder, its table's rows, and how many variants ran now.

    ``geometries`` counts how often this run computed stages 1–2 (the part and its candidates):
    one task per distinct geometry of the variants it ran, whatever else varies (a given mass
    included), plus any variant that had to pose its part itself.
    """

    outdir: Path
    rows: tuple[dict[str, Any], ...]
    ran: int
    skipped: int
    seconds: float
    dashboard: str = ""
    geometries: int = 0

    @property
    def failed(self) -> int:
        return sum(1 for r in self.rows if r.get("exit_status") != 0)

    def to_dict(self) -> dict[str, Any]:
        return {
            "outdir": str(self.outdir),
            "variants": len(self.rows),
            "ran": self.ran,
            "skipped": self.skipped,
            "failed": self.failed,
            "seconds": self.seconds,
            "dashboard": self.dashboard,
            "geometries": self.geometries,
        }


def _report_link(variant_id: str, files: Mapping[str, bytes]) -> str:
    name = "report.html" if "report.html" in files else "result.json"
    return f"variants/{variant_id}/{name}" if name in files else f"variants/{variant_id}/"


def write_tables(folder: StudyFolder, plan: StudyPlan, rows: Sequence[Mapping[str, Any]]) -> None:
    """study.csv, study.parquet and study.html from the rows written so far."""
    from kcdesign.study.report import write_study_report

    ordered = sorted(rows, key=lambda r: str(r["variant"]))
    cols = columns_of(ordered, plan.keys)
    write_csv(folder.path / "study.csv", ordered, cols)
    write_parquet(folder.path / "study.parquet", ordered, cols)
    write_study_report(folder.path / "study.html", plan, ordered)


@dataclass(frozen=True)
class Cluster:
    """Where :func:`run_study` runs its variants when it is given no open connection.

    Attributes
    ----------
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default a LocalCluster on
        this machine.
    workers : int, optional
        Worker processes of the LocalCluster (default one per core).
    timeout_s : float
        How long to wait for ``scheduler``, s.
    """

    scheduler: str | None = None
    workers: int | None = None
    timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S

    def connect(self) -> Connection:
        """A connection to the scheduler or a new LocalCluster (:func:`connect`)."""
        return connect(self.scheduler, workers=self.workers, timeout_s=self.timeout_s)


@dataclass(frozen=True)
class StudyHooks:
    """What :func:`run_study` tells its caller while it runs (a face's progress line).

    Attributes
    ----------
    on_variant : callable, optional
        ``on_variant(row, done, total)`` after each variant is written.
    on_connect : callable, optional
        ``on_connect(dashboard_link)`` once connected (the link is empty without a dashboard).
    """

    on_variant: Callable[[dict[str, Any], int, int], None] | None = None
    on_connect: Callable[[str], None] | None = None


def run_study(
    plan: StudyPlan,
    outdir: str | Path,
    *,
    cluster: Cluster | None = None,
    connection: Connection | None = None,
    resume: bool = False,
    force: bool = False,
    reports: bool = True,
    hooks: StudyHooks | None = None,
) -> StudyResult:
    """Run every unfinished variant of ``plan`` into ``outdir``.

    Parameters
    ----------
    plan : StudyPlan
        From :func:`plan_study`.
    outdir : path
        The study folder (see the module docstring).
    cluster : Cluster, optional
        The scheduler to connect to, or the workers of a LocalCluster (default
        ``Cluster()``: a LocalCluster with one worker per core); closed at the end.
    connection : Connection, optional
        An open connection to use (and leave open) instead.
    resume : bool
        Keep the finished variants of the study in ``outdir`` and run the others.
    force : bool
        Replace a non-empty ``outdir``.
    reports : bool
        Write each variant's whole design output (report.html, figures, …); else only
        result.json and spec.toml.
    hooks : StudyHooks, optional
        Called after each variant and once connected.

    Raises
    ------
    InputError
        ``outdir`` cannot take the study; the scheduler does not answer (nothing is written).
    KeyboardInterrupt
        Passed on after the tables of the finished variants are written.
    """
    t0 = time.perf_counter()
    hooks = StudyHooks() if hooks is None else hooks
    folder = StudyFolder(outdir)
    folder.check(plan, resume=resume, force=force)
    own = connection is None
    conn = connection or (cluster or Cluster()).connect()
    if hooks.on_connect is not None:
        hooks.on_connect(conn.dashboard)
    try:
        with folder.lock():
            folder.start(plan, resume=resume, force=force)
            done = folder.finished() if resume else {}
            known = {v.id for v in plan.variants}
            rows = {k: r for k, r in done.items() if k in known}
            pending = [v for v in plan.variants if v.id not in rows]
            ran, geometries = _run_pending(
                conn, plan, folder, pending, rows, reports, hooks.on_variant
            )
            write_tables(folder, plan, list(rows.values()))
    finally:
        if own:
            conn.close()
    ordered = tuple(sorted(rows.values(), key=lambda r: str(r["variant"])))
    return StudyResult(
        folder.path,
        ordered,
        ran,
        len(plan.variants) - len(pending),
        time.perf_counter() - t0,
        conn.dashboard,
        geometries,
    )


def _run_pending(
    conn: Connection,
    plan: StudyPlan,
    folder: StudyFolder,
    pending: Sequence[Variant],
    rows: dict[str, dict[str, Any]],
    reports: bool,
    on_variant: Callable[[dict[str, Any], int, int], None] | None,
) -> tuple[int, int]:
    """Run ``pending``; returns how many variants ran and how many geometries were computed."""
    if not pending:
        return 0, 0
    distributed = _distributed()
    client = conn.client
    import uuid

    # unique per run: a resumed study must not meet the cancelled tasks of the stopped one
    tag = f"{plan.fingerprint}-{uuid.uuid4().hex[:8]}"
    geometries: dict[str, Any] = {}
    futures = {}
    for v in pending:
        g = pipe.geometry_key(v.spec)
        if g not in geometries:
            geometries[g] = client.submit(
                _geometry_task, v.spec, f"{tag}-{g}", key=f"kcd-geometry-{tag}-{g}"
            )
        fut = client.submit(
            _variant_task, v.spec, geometries[g], reports, key=f"kcd-variant-{tag}-{v.id}"
        )
        futures[fut] = v
    ran = 0
    computed = len(geometries)  # one task per distinct geometry, plus any run that posed its own
    last_table = time.monotonic()
    try:
        for fut in distributed.as_completed(list(futures)):
            v = futures[fut]
            try:
                outcome: pipe.RunOutcome = fut.result()
            except Exception as exc:  # the task failed for good (e.g. killed too often)
                files = {"spec.toml": pipe.spec_text(v.spec).encode()}
                outcome = pipe.RunOutcome(1, "lost", f"{type(exc).__name__}: {exc}", None, files, 0)
            row = make_row(
                v.id,
                v.values,
                status=outcome.status,
                exit_status=outcome.exit_status,
                reason=outcome.reason,
                seconds=outcome.seconds,
                report=_report_link(v.id, outcome.files),
                result=outcome.result,
            )
            folder.write_variant(v.id, row, outcome.files)
            rows[v.id] = row
            ran += 1
            computed += outcome.prepared_geometry
            fut.release()
            if time.monotonic() - last_table > 2.0:
                ordered = sorted(rows.values(), key=lambda r: str(r["variant"]))
                write_csv(folder.path / "study.csv", ordered, columns_of(ordered, plan.keys))
                last_table = time.monotonic()
            if on_variant is not None:
                on_variant(row, len(rows), len(plan.variants))
    except BaseException:
        for f in futures:
            f.cancel()
        with contextlib.suppress(Exception):
            write_tables(folder, plan, list(rows.values()))
        raise
    for g in geometries.values():
        g.release()
    return ran, computed
