"""The RobIAS navigation core: pure computation, no I/O but parsing text it is handed.

Everything in here works in SI units (metres, radians, seconds). Files are in
millimetres and degrees; the parsers convert at the boundary.
"""
