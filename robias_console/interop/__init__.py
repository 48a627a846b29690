"""Our maps and robot in the tools people already use: ARIA, ROS/Nav2, Foxglove, a browser."""
