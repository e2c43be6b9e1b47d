#pragma once
// `topex sim --serve`: the simulated world in real time as a drone on the wire, for topexd to
// fly (hardware in the loop): VLP-16 packets and MAVLink pose out, setpoints in.

#include "sim_command.hpp"

namespace topex {

// Runs until the time limit or SIGINT/SIGTERM and writes the run folder; the exit code is 0,
// or 2 for bad input (nothing started).
int runServe(const SimOptions& options);

}  // namespace topex
