"""Recordings from files: CWRU .mat, CSV, WAV, the .npz of `bearing-twin simulate`, and .mcap bags.

numpy and scipy only, no ROS: an .mcap file is handed to bearing_twin.bags at the moment one is read.
"""
from bearing_twin.io.recordings import Recording, load_signal

__all__ = ['Recording', 'load_signal']
