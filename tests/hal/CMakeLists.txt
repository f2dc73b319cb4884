# Tests of the hal module, one folder per library: can/ (CAN bus interface, in-memory and SocketCAN
# buses), canopen/ (the CiA 301/402 drive layer and the in-process drive emulator), master/ (the
# master device interface and its backends).
teleop_add_subdirectories()
