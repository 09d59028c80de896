#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes docs/scale.md: throughput of the two batch kinds as workers are added on this machine,
and what splitting them costs. Each figure is the median wall time of REPEAT runs (cold caches
are not separated: every run is a new process, as a cluster's task would be).

  - `p4pcal pose` on the real chessboard set repeated to 520 images: --threads 1 and 2; two
    shards (--shard 1/2, 2/2) run at once; p4pcal.pose_images on a dask.bag over a
    distributed.LocalCluster of 1 and 2 worker processes (the cluster's start excluded).
  - `p4pcal simulate` of the seed design: --threads 1 and 2; two shards of the rows at once.

Usage (from the source tree, after a Release build): make scale   (bench/scale.py BUILD OUTPUT.md)
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

BUILD, OUTPUT = sys.argv[1], sys.argv[2]
SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOOL = os.path.join(BUILD, "p4pcal")
SET = os.path.join(SOURCE, "data", "opencv-chessboard-9x6-left")
CAMERA = os.path.join(SET, "camera.yaml")
SPEC = "checkerboard:9x6:25"
REPEAT = 3
IMAGES = sorted(os.path.join(SET, f) for f in os.listdir(SET) if f.endswith(".jpg")) * 40
TRIALS = 20000


def median_seconds(run):
    times = []
    for _ in range(REPEAT):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def tool(*args):
    subprocess.run([TOOL, *map(str, args)], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def at_once(commands):
    running = [subprocess.Popen([TOOL, *map(str, c)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
               for c in commands]
    for p in running:
        if p.wait() != 0:
            raise SystemExit(f"failed: {p.args}")


def pose_args(*extra):
    return ["pose", "--camera", CAMERA, "--target", SPEC, "--quiet", "--images", *IMAGES, *extra]


def simulate_args(*extra):
    return ["simulate", "--trials", TRIALS, "--csv", os.devnull, *extra]


def dask_rate(workers):
    import dask.bag
    import distributed
    sys.path.insert(0, os.path.join(BUILD, "python"))

    def partition(paths, run):
        # `run` makes each run's tasks new keys: a cluster would return a finished key's result
        # from memory, not compute it again.
        import p4pcal
        poses = p4pcal.pose_images(p4pcal.load_camera(CAMERA), p4pcal.target(SPEC), list(paths), threads=1)
        return [p.status for p in poses]

    with tempfile.TemporaryDirectory() as scratch, \
            distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                     local_directory=scratch) as cluster, distributed.Client(cluster):
        bag = dask.bag.from_sequence(IMAGES, npartitions=8 * workers)
        bag.map_partitions(partition, run=-1).compute()  # the workers' imports and first calls
        runs = iter(range(REPEAT))
        seconds = median_seconds(lambda: bag.map_partitions(partition, run=next(runs)).compute())
    return len(IMAGES) / seconds


def simulated_trials():
    """The trials of one run of simulate_args() (the CSV's trials column, one row per six quantities)."""
    with tempfile.TemporaryDirectory() as scratch:
        path = os.path.join(scratch, "simulate.csv")
        tool("simulate", "--trials", TRIALS, "--csv", path)
        with open(path) as f:
            return sum(int(line.split(",")[8]) for line in f.readlines()[1:]) // 6


def main():
    n = len(IMAGES)
    pose1 = n / median_seconds(lambda: tool(*pose_args("--threads", 1)))
    pose2 = n / median_seconds(lambda: tool(*pose_args("--threads", 2)))
    pose_shards = n / median_seconds(lambda: at_once([pose_args("--threads", 1, "--shard", f"{k}/2") for k in (1, 2)]))
    dask1, dask2 = dask_rate(1), dask_rate(2)
    total = simulated_trials()
    sim1 = total / median_seconds(lambda: tool(*simulate_args("--threads", 1)))
    sim2 = total / median_seconds(lambda: tool(*simulate_args("--threads", 2)))
    sim_shards = total / median_seconds(lambda: at_once([simulate_args("--threads", 1, "--shard", f"{k}/2") for k in (1, 2)]))
    with open(OUTPUT, "w") as out:
        out.write(TEXT.format(n=n, cores=os.cpu_count(), trials=TRIALS, total_trials=total, pose1=pose1, pose2=pose2,
                              pose_shards=pose_shards, dask1=dask1, dask2=dask2, sim1=sim1 / 1e6, sim2=sim2 / 1e6,
                              sim_shards=sim_shards / 1e6))


TEXT = """# Batches beyond one machine

Regenerate: `make scale` (bench/scale.py; a Release build, {cores} cores here). Medians of 3 runs;
each run is a new process (what a cluster's task pays), so first calls are included.

## On this machine

| batch | 1 worker | 2 workers | 2 shards at once (`--shard 1/2`, `2/2`, 1 thread each) |
|---|---|---|---|
| `p4pcal pose`, {n} images | {pose1:.0f} images/s | {pose2:.0f} images/s (`--threads 2`) | {pose_shards:.0f} images/s |
| `p4pcal.pose_images` on a `dask.bag`, `distributed.LocalCluster` | {dask1:.0f} images/s | {dask2:.0f} images/s (2 worker processes) | |
| `p4pcal simulate`, seed design, {trials} trials per row ({total_trials} trials) | {sim1:.2f} M trials/s | {sim2:.2f} M trials/s (`--threads 2`) | {sim_shards:.2f} M trials/s |

On {cores} cores the second worker is the second core; past one machine the rates add, the work
being independent per image and per Monte Carlo row.

## How to split a batch

- **Images, with Python on the workers: Dask.** Map `p4pcal.pose_images` over a `dask.bag` of paths,
  each partition one call (the library's threads inside it, or `threads=1` and more workers), with the
  `Camera` and `Target` as arguments (they pickle: a camera as its OpenCV file, to the bit, a target as
  its spec); return `[p.to_dict() for p in poses]` (a `Pose` stays in its worker; the dicts are the
  CSV's columns and values). `dask.bag` keeps the input order, so the merged list is the single-process CSV row for row
  (`tests/python/test_cluster.py` runs it on a 2-worker `LocalCluster`). `pandas.DataFrame(rows)`
  takes it.
- **Images, without Python: `p4pcal pose --shard K/N`.** Share K of N contiguous shares of the
  inputs, in their order; shards 2..N write no CSV header, so `cat` of the shards' CSVs is the
  unsharded CSV byte for byte (tested for 1 to 20 shards). A Slurm array:
  `p4pcal pose ... --shard $((SLURM_ARRAY_TASK_ID + 1))/$SLURM_ARRAY_TASK_COUNT --csv part_$SLURM_ARRAY_TASK_ID.csv`;
  GNU parallel: `parallel p4pcal pose ... --shard {{}}/8 --csv part{{}}.csv ::: $(seq 8)`.
- **Calibration's detection: `p4pcal detect --shard K/N --corners part_K.corners`**, then one
  `p4pcal calibrate --corners` on the concatenated files (shards 2..N write no header line): the
  same corners file as one detect over every image, so the same camera file (tested with 4 and 20
  shards). The solve itself is one problem over all views (seconds), not a batch.
- **Monte Carlo: `p4pcal simulate --shard K/N`.** The unit is a row (estimator, attitude, source):
  each row's trials are seeded by the row and the trial's index, and its ratio's threshold is the whole
  run's, so a shard's rows are the whole run's rows to the last bit and `cat` of the shards' CSVs is
  the unsharded CSV (tested for 1, 5 and 60 shards of 54 rows). More shards than rows leaves shares
  empty; a study of one row with many trials is split by seeds instead (`--seed`), whose results are
  independent runs, not one run's.
"""

if __name__ == "__main__":
    main()
