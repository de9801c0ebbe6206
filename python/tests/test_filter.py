import pathlib

import numpy as np
import pytest

import hemline

ROOT = pathlib.Path(__file__).resolve().parents[2]

LISTING_41 = (ROOT / "tests" / "data" / "thesis_listing_4_1.xml").read_text()  # shared with C++


def test_listing_41_on_the_synthetic_tabletop():
    cam = hemline.SyntheticScene.default_camera()
    f = hemline.SyntheticScene.tabletop(0).render_frame(cam)
    cfg = hemline.FilterConfig.parse(LISTING_41)
    assert cfg.group_ids == ["Tabletop", "Robot", "Workspace"]
    ws = np.eye(4)
    ws[2, 3] = 0.2
    prims = [hemline.Primitive("box", "tabletop", np.eye(4), [1.2, 1.2, 0.01]),
             hemline.Primitive("box", "workspace", ws, [1.2, 1.2, 0.4])]
    cloud = f.cloud
    a = hemline.OrganizedCloud.from_xyz(cloud.xyz.copy())
    r = hemline.apply_filter(cfg, prims, cloud)
    assert not r["organized_output"] and r["output_points"] == len(cloud)
    assert (cloud.xyz[:, 2] > 0.005).all()
    r2 = hemline.apply_filter(cfg, prims, a, reference=True)
    assert r2["output_points"] == r["output_points"] and r2["groups"] == r["groups"]


def test_robot_primitives_and_errors():
    robot = hemline.RobotModel.from_urdf_file(ROOT / "data" / "robot" / "bimanual.urdf")
    assert len(robot.joint_names) == 44
    prims = robot.collision_primitives(robot.zero_positions())
    assert len(prims) == 124
    q = robot.zero_positions()
    q["nope"] = 0.0
    with pytest.raises(ValueError, match="'nope' is not a movable joint"):
        robot.link_poses(q)
    with pytest.raises(ValueError, match="unknown group id"):
        hemline.FilterConfig.parse('<pointcloudfilter><remove><group id="X" part="inner"/></remove></pointcloudfilter>')


def test_filterdepthimg_returns_the_filtered_depth():
    cfg = hemline.FilterConfig.parse('<pointcloudfilter><primitivegroup id="A" regex="a"/>'
                                     '<filterdepthimg value="0"><group id="A" part="inner"/></filterdepthimg></pointcloudfilter>')
    xyz = np.zeros((2, 3, 3), np.float32)
    xyz[0, 0] = (5, 5, 5)
    c = hemline.OrganizedCloud.from_xyz(xyz)
    r = hemline.apply_filter(cfg, [hemline.Primitive("sphere", "a", np.eye(4), [1, 1, 1])], c, depth=np.ones((2, 3), np.float32))
    assert r["depth"][0, 0] == 1 and r["depth"][1, 2] == 0 and r["actions"][0]["points"] == 5
