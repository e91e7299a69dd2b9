"""Shared fixtures of the tests."""
import pytest


@pytest.fixture
def ros_world(tmp_path):
    """A fresh DDS domain with a probe node (tests/ros_helpers.RosWorld); every node set started in it
    is stopped and the probe closed when the test ends, passed or failed."""
    from ros_helpers import RosWorld         # needs rclpy: imported only by the tests that use it
    world = RosWorld(tmp_path)
    try:
        yield world
    finally:
        world.close()
