"""The RobIAS simulator: a PeopleBot in a pymunk world, with laser, sonar, bumpers and odometry.

May use ``core``'s world model and geometry; never imports ``robias_console``.

Modules
-------
scenario   the scenario TOML format: :func:`load_scenario`, :func:`parse_scenario`
simulator  :class:`Simulator` (``step(command) -> SensorFrame``, ``truth() -> core.truth.Truth``)
robot      the robot body: limits, control body, bumpers
contents   walls, doors (gaps), obstacles, people
sensors    laser and sonar models
raycast    vectorised ray casting and the static segment grid
odometry   dead reckoning with systematic and random error
"""
