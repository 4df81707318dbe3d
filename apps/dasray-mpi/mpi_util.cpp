#include "mpi_util.h"

#include <cstdio>
#include <fstream>

namespace dasray::mpi {

World world() {
  World w;
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size);
  return w;
}

bool any_failed(const std::string& error) {
  const World w = world();
  int mine = error.empty() ? w.size : w.rank, first = w.size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == w.size) return false;
  if (first == w.rank) {
    std::fprintf(stderr, "dasray-mpi: rank %d: %s\n", w.rank, error.c_str());
    std::fflush(stderr);
  }
  return true;
}

std::string broadcast_string(const std::string& s, int root) {
  long long n = static_cast<long long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, MPI_COMM_WORLD);
  std::string out = s;
  out.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
  return out;
}

void broadcast_doubles(std::vector<double>* v, int root) {
  long long n = static_cast<long long>(v->size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, MPI_COMM_WORLD);
  v->resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(v->data(), static_cast<int>(n), MPI_DOUBLE, root, MPI_COMM_WORLD);
}

std::uint64_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      std::uint64_t kb = 0;
      in >> kb;
      return kb * 1024;
    }
    std::getline(in, key);
  }
  return 0;
}

}  // namespace dasray::mpi
