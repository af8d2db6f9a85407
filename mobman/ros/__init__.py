"""ROS 2 in and out (docs/ros2.md): recorded runs (rosbag2) as motions, JointTrajectory, Twist and Path in and out.

``rosbags`` (the extra ``mobman[ros]``) is imported only by the functions that read or write bags
(:mod:`mobman.ros.bag`), PyYAML only by those that read or write YAML.

- :mod:`mobman.ros.bag`: rosbag2 files, read and written.
- :mod:`mobman.ros.resample`: stamps checked, signals smoothed (smoothing spline or Savitzky-Golay).
- :mod:`mobman.ros.recording`: a recorded run as a motion; :mod:`mobman.ros.run`: its verdicts and files.
- :mod:`mobman.ros.compare`: measured efforts against the model's.
- :mod:`mobman.ros.interpolation`: points joined as ros2_control's joint_trajectory_controller joins them.
- :mod:`mobman.ros.trajectory`: JointTrajectory in, and a motion out; :mod:`mobman.ros.base_path`: Twist and Path in.
- :mod:`mobman.ros.scenario`: scenario files with [source], [trajectory] and ROS [platform] tables.
"""
