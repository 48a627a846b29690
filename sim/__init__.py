"""The RobIAS simulator: a PeopleBot in a pymunk world, with laser, sonar, bumpers and odometry.

May use ``core``'s world model and geometry; never imports ``robias_console``.
"""
