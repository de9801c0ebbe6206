"""Views of a cloud's channels never dangle: they keep the cloud alive, and when C++ replaces
or reallocates a channel (assigning Frame.cloud, apply_filter, enabling a channel) the views keep
the old buffer (a snapshot) instead of pointing at freed or reused memory. CI also runs this file
under valgrind (tests/hostile/run_lifetime_valgrind.sh): an invalid read or write fails it."""
import gc

import numpy as np

import hemline


def cloud_of(value, shape=(4, 6)):
    xyz = np.full(shape + (3,), value, np.float32)
    return hemline.OrganizedCloud.from_xyz(xyz)


def test_frame_cloud_reassigned_under_a_view():
    f = hemline.Frame()
    f.cloud = cloud_of(1.0)
    v = f.cloud.xyz
    f.cloud = cloud_of(2.0, (8, 10))  # larger: the old buffer would be freed
    gc.collect()
    junk = [bytearray(b"\xff" * 4096) for _ in range(64)]  # would reuse freed memory
    assert v.shape == (4, 6, 3) and np.all(v == 1.0)
    v[:] = 7.0  # writes into the view's own buffer, nothing else
    assert np.all(f.cloud.xyz == 2.0)
    assert all(b == b"\xff" * 4096 for b in junk)


def test_views_survive_the_frame_and_the_cloud():
    f = hemline.Frame()
    f.cloud = cloud_of(3.0)
    v = f.cloud.xyz
    del f
    gc.collect()
    assert np.all(v == 3.0)
    w = cloud_of(4.0).xyz  # the cloud object exists only through its view
    gc.collect()
    assert np.all(w == 4.0)


def remove_all_config():
    return hemline.FilterConfig.parse(
        '<pointcloudfilter><primitivegroup id="All" regex="all"/>'
        '<remove><group id="All" part="inner"/></remove></pointcloudfilter>', "test")


def test_apply_filter_does_not_hand_a_viewed_buffer_to_another_cloud():
    cfg = remove_all_config()
    prim = hemline.Primitive("box", "all", np.eye(4), [10.0, 10.0, 10.0])
    a = hemline.OrganizedCloud.from_xyz(np.random.default_rng(1).random((50, 3), np.float32))
    old = a.xyz
    snapshot = old.copy()
    hemline.apply_filter(cfg, [prim], a)  # removes every point: the channel is compacted
    assert len(a) == 0
    # A second cloud filtered on the same thread keeps half its points: they are compacted into
    # the spare buffer the first call left (which held a's points).
    pts = np.zeros((50, 3), np.float32)
    pts[::2] = 9.0  # outside the box: kept
    b = hemline.OrganizedCloud.from_xyz(pts)
    hemline.apply_filter(remove_all_config(), [prim], b)
    assert len(b) == 25
    gc.collect()
    assert np.array_equal(old, snapshot)


def test_enabling_a_channel_keeps_other_views_valid():
    c = cloud_of(5.0)
    v = c.xyz
    c.rgb = np.zeros((4, 6, 3), np.uint8)  # enables rgb (a reallocation of the cloud's channels)
    c.label = np.ones((4, 6), np.uint32)
    gc.collect()
    assert np.all(v == 5.0)
    c.xyz = np.full((4, 6, 3), 6.0, np.float32)  # the cloud's current buffer
    assert np.all(c.xyz == 6.0)
