# keypose-cli: the command line; keypose: the GUI. Both thin shells over keypose_core.
