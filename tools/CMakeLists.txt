# tools/: drive emulator (drivesim), master probe, plotting. Each tool has its own subdirectory.
teleop_add_subdirectories()
