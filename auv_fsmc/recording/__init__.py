"""MCAP recording in rosbag2's layout, reading (tolerant of crashed files), replay and reports."""
