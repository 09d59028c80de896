# SPDX-License-Identifier: Apache-2.0
"""A batch split across workers with an existing engine: p4pcal.pose_images mapped over a
dask.bag of image paths on a distributed.LocalCluster of two worker processes; the merged
table equals the single-process CLI's CSV row for row (docs/scale.md)."""
import pytest

from conftest import CHESSBOARD, TARGET_SPEC, assert_rows_equal, read_csv, run_cli

CAMERA = str(CHESSBOARD / "camera.yaml")


def pose_partition(paths, camera, target):
    """What each worker runs on its share: the library's batch call, rows as dicts (the results
    stay in the worker; dicts of numbers and strings travel). The camera and the target travel
    pickled (a camera as its OpenCV file, a target as its spec)."""
    import p4pcal
    return [p.to_dict() for p in p4pcal.pose_images(camera, target, list(paths), threads=1)]


class Row:
    """A merged row as assert_rows_equal takes it."""

    def __init__(self, d):
        self.d = d

    def to_dict(self):
        return self.d


def test_dask_bag_on_a_local_cluster_equals_the_cli_csv(chessboard_images, tmp_path):
    import p4pcal
    bag = pytest.importorskip("dask.bag")
    distributed = pytest.importorskip("distributed")
    csv_path = tmp_path / "poses.csv"
    run_cli("pose", "--camera", CAMERA, "--target", TARGET_SPEC, "--csv", csv_path, "--images", *chessboard_images)
    header, cli_rows = read_csv(csv_path)
    # The real set three times over, in 6 partitions: every worker gets several, in any order.
    paths = chessboard_images * 3
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  local_directory=str(tmp_path)) as cluster, distributed.Client(cluster) as client:
        camera, target = p4pcal.load_camera(CAMERA), p4pcal.target(TARGET_SPEC)
        rows = bag.from_sequence(paths, npartitions=6).map_partitions(pose_partition, camera, target).compute()
        assert len(client.scheduler_info()["workers"]) == 2
    # A bag keeps its order: the merged table is the CLI's, three times, row for row.
    assert_rows_equal([Row(r) for r in rows], header, cli_rows * 3)
