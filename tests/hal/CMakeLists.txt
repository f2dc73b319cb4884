# Tests of the hal module, one folder per library: can/ (CAN bus interface, in-memory and SocketCAN
# buses), canopen/ (the CiA 301/402 drive layer), master/ (the master device interface and its
# backends), sim/ (the in-process drive emulator).
teleop_add_subdirectories()
