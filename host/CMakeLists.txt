# Host layer: owns state, orders kernel calls, I/O, configuration, the command line.
add_subdirectory(io)
add_subdirectory(config)
