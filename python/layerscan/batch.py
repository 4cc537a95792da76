# SPDX-License-Identifier: BSD-3-Clause
"""Many recordings at once: `layerscan batch INPUTS... --out DIR`.

Each input is described by exactly what `layerscan run INPUT --json FILE` does (the same code,
called in a worker), so `DIR/<input stem>.jsonl` holds the same bytes; `DIR/summary.json` lists
per input the frames, the landmarks per layer (the paper's Table I counts), the seconds taken
and the error, if any. Inputs run in parallel worker processes on this machine (`workers`), or
as tasks of a Ray cluster (`ray`: an address, or "local" for a Ray started here; the `ray`
extra). An output is written to a hidden temporary file and renamed when its input is done, so
a finished output is always whole; a rerun skips inputs whose output exists unless `force`.
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import io
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

from .sources import BAG_SUFFIXES, CARMEN_SUFFIXES, IMAGE_SUFFIXES

#: Files a folder of recordings is searched for (a folder that is itself a source is one input).
RECORDING_SUFFIXES = (".oni", ".pcd", *BAG_SUFFIXES, *CARMEN_SUFFIXES)
SUMMARY = "summary.json"
KINDS = ("rupture_points", "breakpoints", "lines", "curves", "real_corners", "virtual_corners")


@dataclass(frozen=True)
class Job:
    """One input and the output it becomes."""

    input: str
    output: str


def _is_source_folder(path: Path) -> bool:
    """A folder that `layerscan run` reads as one source: a ROS 2 bag, TUM's layout, or a
    folder of .pcd files or depth images and no other recordings (a folder that also holds
    .oni files, bags or logs is a folder of recordings, each .pcd file one of them)."""
    if (path / "metadata.yaml").is_file() or (path / "depth.txt").is_file():
        return True
    files = [p for p in path.iterdir() if p.is_file()]
    frames = any(p.suffix.lower() in (".pcd", *IMAGE_SUFFIXES) for p in files)
    others = any(
        p.name.lower().endswith(RECORDING_SUFFIXES) and p.suffix.lower() != ".pcd" for p in files
    )
    return frames and not others


def expand_inputs(inputs) -> list[str]:
    """Files, folders and globs as a sorted list of sources without repeats: a folder that is a
    source is one input; another folder stands for the recordings (and source folders) in it.
    FileNotFoundError for an input that matches nothing."""
    out: list[str] = []
    for pattern in inputs:
        matches = (
            sorted(glob.glob(str(pattern))) if glob.has_magic(str(pattern)) else [str(pattern)]
        )
        if not matches or not all(Path(m).exists() for m in matches):
            raise FileNotFoundError(f"no such input: '{pattern}'")
        for m in matches:
            p = Path(m)
            if p.is_dir() and not _is_source_folder(p):
                inner = sorted(
                    q
                    for q in p.iterdir()
                    if not q.name.startswith(".")
                    and (
                        (q.is_file() and q.name.lower().endswith(RECORDING_SUFFIXES))
                        or (q.is_dir() and _is_source_folder(q))
                    )
                )
                if not inner:
                    raise FileNotFoundError(f"'{p}': no recordings in it")
                out += [str(q) for q in inner]
            else:
                out.append(str(p))
    seen, unique = set(), []
    for s in out:
        key = os.path.realpath(s)
        if key not in seen:
            seen.add(key)
            unique.append(s)
    return unique


def _stem(path: str) -> str:
    name = Path(path).name
    for suffix in (".log.gz", ".clf.gz"):
        if name.lower().endswith(suffix):
            return name[: -len(suffix)]
    return Path(name).stem if Path(path).is_file() else name


def plan(inputs, out_dir) -> list[Job]:
    """A job per input: DIR/<stem>.jsonl, stems made unique by the folder above them."""
    jobs, used = [], set()
    for i in inputs:
        stem = _stem(i)
        if stem in used:
            stem = f"{Path(i).resolve().parent.name}_{stem}"
        base, k = stem, 2
        while stem in used:
            stem, k = f"{base}_{k}", k + 1
        used.add(stem)
        jobs.append(Job(i, str(Path(out_dir) / f"{stem}.jsonl")))
    return jobs


def run_argv(args: argparse.Namespace) -> list[str]:
    """The `layerscan run` options (cli.add_run_options) of a namespace, as arguments."""
    from .cli import add_run_options

    p = argparse.ArgumentParser(add_help=False)
    add_run_options(p)
    argv = []
    for action in p._actions:
        value = getattr(args, action.dest, action.default)
        if value == action.default or value is None:
            continue
        flag = action.option_strings[0]
        argv += [flag] if isinstance(action, argparse._StoreTrueAction) else [flag, str(value)]
    return argv


def _landmarks(path: Path) -> tuple[int, list[dict]]:
    """(frames, per layer the Table I counts summed over the frames) of a JSON lines file."""
    frames, layers = 0, []
    with open(path) as f:
        for line in f:
            frames += 1
            for k, layer in enumerate(json.loads(line)["layers"]):
                if k == len(layers):
                    layers.append(
                        {
                            "layer": k + 1,
                            "z_min": layer["z_min"],
                            "z_max": layer["z_max"],
                            **{kind: 0 for kind in KINDS},
                        }
                    )
                counts = layers[k]
                for kind in ("rupture_points", "breakpoints", "lines", "curves"):
                    counts[kind] += len(layer[kind])
                real = sum(c["kind"] == "real" for c in layer["corners"])
                counts["real_corners"] += real
                counts["virtual_corners"] += len(layer["corners"]) - real
    return frames, layers


def describe_one(job: Job, argv: list[str]) -> dict:
    """Runs `layerscan run INPUT --json TMP ARGV` here and renames TMP to the job's output when
    it succeeds; the input's summary entry (an error instead of counts when it failed)."""
    from . import cli

    out = Path(job.output)
    tmp = out.with_name(f".{out.name}.partial")
    t0 = time.perf_counter()
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            code = cli.main(["run", job.input, "--json", str(tmp), *argv])
        except SystemExit as e:  # argparse refusing an option
            code = e.code if isinstance(e.code, int) else 2
        except Exception as e:  # noqa: BLE001 - a bug must not stop the other inputs
            code = 3
            stderr.write(f"layerscan: error: {type(e).__name__}: {e}\n")
    entry = {
        "input": job.input,
        "output": str(out),
        "seconds": round(time.perf_counter() - t0, 3),
        "warnings": [
            line.removeprefix("layerscan: warning: ")
            for line in stderr.getvalue().splitlines()
            if "warning:" in line
        ],
    }
    if code == 0 and tmp.exists():
        # Renamed first: a Ctrl-C from here on leaves the whole output in place (run() counts
        # it from the file when this entry never comes back).
        os.replace(tmp, out)
        entry["frames"], entry["layers"] = _landmarks(out)
        entry["error"] = None
    else:
        with contextlib.suppress(OSError):
            tmp.unlink()
        errors = [line for line in stderr.getvalue().splitlines() if "error" in line]
        entry["error"] = (errors[-1] if errors else f"exit code {code}").removeprefix(
            "layerscan: error: "
        )
        if code == 130:
            entry["error"] = "interrupted"
    return entry


def _serial(jobs, argv):
    for job in jobs:
        yield describe_one(job, argv)


def _processes(jobs, argv, workers):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # spawn: the workers start clean (no copy of this process's threads, e.g. a grabber's)
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn")
    ) as pool:
        futures = [pool.submit(describe_one, job, argv) for job in jobs]
        reported = set()
        try:
            for f in as_completed(futures):
                reported.add(f)
                yield f.result()
        except BaseException:  # Ctrl-C: stop, then report what finished meanwhile
            pool.shutdown(wait=True, cancel_futures=True)
            for f in futures:
                if f not in reported and f.done() and not f.cancelled() and f.exception() is None:
                    yield f.result()
            raise


def _ray(jobs, argv, address):
    try:
        import ray
    except ImportError as e:
        raise ValueError("--ray needs Ray: pip install 'layerscan[ray]'") from e
    started = not ray.is_initialized()
    if started:
        ray.init(
            address=None if address == "local" else address,
            include_dashboard=False,
            log_to_driver=False,
            configure_logging=False,
        )
    try:
        task = ray.remote(describe_one)
        pending = [task.remote(job, argv) for job in jobs]
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                yield ray.get(done[0])
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started:
            ray.shutdown()


def run(
    inputs,
    out,
    argv=(),
    *,
    workers: int | None = None,
    ray: str | None = None,
    force: bool = False,
    progress: bool = True,
) -> dict:
    """Describes every input (files, folders, globs) into out/<stem>.jsonl, as `layerscan run
    INPUT --json` with the run options argv would; returns (and writes to out/summary.json) the
    summary: {"inputs": [per input: input, output, frames, layers, seconds, error or None,
    skipped], "failed": n, "frames": n, "seconds": s, "workers": n}."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out: '{out}' is a file")
    if workers is not None and workers < 1:
        raise ValueError(f"--workers: must be at least 1, got {workers}")
    jobs = plan(expand_inputs(inputs), out)
    out.mkdir(parents=True, exist_ok=True)
    previous = {}
    if (out / SUMMARY).is_file():
        with contextlib.suppress(ValueError, OSError):
            previous = {e["input"]: e for e in json.loads((out / SUMMARY).read_text())["inputs"]}
    entries, todo = {}, []
    for job in jobs:
        if not force and Path(job.output).is_file():
            old = previous.get(job.input)
            if old and old.get("error") is None:
                entries[job.input] = {**old, "skipped": True}
            else:
                entries[job.input] = _entry_of_output(job, skipped=True)
        else:
            todo.append(job)
    n_workers = workers or os.cpu_count() or 1
    before = {job.output: _stamp(job.output) for job in todo}
    t0 = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), unit="input", disable=None, leave=False)
    try:
        if ray is not None:
            results = _ray(todo, list(argv), ray)
        elif n_workers == 1 or len(todo) <= 1:
            results = _serial(todo, list(argv))
        else:
            results = _processes(todo, list(argv), min(n_workers, len(todo)))
        for entry in results:
            entries[entry["input"]] = {**entry, "skipped": False}
            if bar is not None:
                bar.update()
                bar.set_postfix_str(Path(entry["input"]).name)
    finally:
        if bar is not None:
            bar.close()
        _finished_unreported(todo, before, entries)
        summary = {
            "inputs": [entries[j.input] for j in jobs if j.input in entries],
            "failed": sum(e["error"] is not None for e in entries.values()),
            "frames": sum(e.get("frames") or 0 for e in entries.values()),
            "seconds": round(time.perf_counter() - t0, 3),
            "workers": "ray" if ray is not None else n_workers,
        }
        _write_summary(out / SUMMARY, summary)
    return summary


def _entry_of_output(job: Job, skipped: bool) -> dict:
    """The summary entry of a finished input read back from its output (no time known)."""
    frames, layers = _landmarks(Path(job.output))
    return {
        "input": job.input,
        "output": job.output,
        "frames": frames,
        "layers": layers,
        "seconds": None,
        "error": None,
        "skipped": skipped,
    }


def _stamp(path: str):
    """What tells a file renamed into place from the one that was there: inode, time, size."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns, st.st_size


def _finished_unreported(todo, before, entries) -> None:
    """Inputs whose output was renamed into place during this run, though their result never
    came back (Ctrl-C reaching a worker between the rename and its reply): finished, as the
    rename follows a whole successful run only."""
    for job in todo:
        entry = entries.get(job.input)
        if entry is not None and entry["error"] is None:
            continue
        stamp = _stamp(job.output)
        if stamp is None or stamp == before[job.output]:
            continue
        with contextlib.suppress(OSError, ValueError, KeyError):
            entries[job.input] = _entry_of_output(job, skipped=False)


def _write_summary(path: Path, summary: dict) -> None:
    tmp = path.with_name(f".{path.name}.partial")
    tmp.write_text(json.dumps(summary, indent=2) + "\n")
    os.replace(tmp, path)
