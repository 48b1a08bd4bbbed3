"""ROS bags in and out, without a ROS install (the ``rosbags`` library): ``map-bag`` reads
LaserScan + /tf (or Odometry) from ROS 1 and ROS 2 bags; the writer records runs (``explore
--record``)."""
