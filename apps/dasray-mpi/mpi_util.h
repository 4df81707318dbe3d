#pragma once
// Small MPI helpers for dasray-mpi: agreeing on failure, broadcasting strings and vectors.
#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

namespace dasray::mpi {

struct World {
  int rank = 0, size = 1;
};
World world();

// Every rank calls it at the same point with its own error message (empty: fine). Returns
// true when any rank failed; then the lowest failing rank has printed its message as one
// line "dasray-mpi: rank R: MESSAGE" and every rank should exit 1.
bool any_failed(const std::string& error);

std::string broadcast_string(const std::string& s, int root = 0);
void broadcast_doubles(std::vector<double>* v, int root = 0);

// Peak resident set size of this process (VmHWM), bytes; 0 if unknown.
std::uint64_t peak_rss_bytes();

}  // namespace dasray::mpi
