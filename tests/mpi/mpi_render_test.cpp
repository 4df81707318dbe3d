// dasray-mpi end to end: mpirun with N ranks against the single-process `dasray render`.
// Small volumes and images and one renderer thread per rank keep it to a few minutes on two
// shared cores (ranks beyond the cores are oversubscribed).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "dasray/image.h"
#include "dasray/io.h"
#include "dasray/phantom.h"
#include "test_support.h"

namespace dasray {
namespace {

namespace fs = std::filesystem;

const std::vector<int> kRanks = {1, 2, 3, 4, 5, 7, 8};

std::string mpirun(int n) {
  return std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '") + DASRAY_MPIEXEC + "' " + DASRAY_MPIEXEC_NUMPROC_FLAG + " " + std::to_string(n) + " " +
         DASRAY_MPIEXEC_PREFLAGS + " '" + DASRAY_MPI_CLI + "' ";
}

int max_lsb(const Image8& a, const Image8& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  int worst = 0;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i)
    worst = std::max(worst, std::abs(int(a.pixels[i]) - int(b.pixels[i])));
  return worst;
}

double psnr(const Image8& a, const Image8& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) sum += std::pow(double(a.pixels[i]) - double(b.pixels[i]), 2);
  return sum == 0 ? INFINITY : 10 * std::log10(255.0 * 255.0 * double(a.pixels.size()) / sum);
}

struct Renders {
  fs::path dir = test::temp_dir();
  // The single-process image of `args`, then dasray-mpi's with n ranks.
  Image8 single(const std::string& args) {
    const fs::path out = dir / "single.png";
    std::string log;
    // dasray-mpi frames the volume's box (content framing needs the whole volume on one rank).
    EXPECT_EQ(test::run_cli("render " + args + " --fit box --threads 1 -o '" + out.string() + "'", &log), 0) << log;
    return read_png(out);
  }
  Image8 mpi(int n, const std::string& args, std::string* log_out = nullptr) {
    const fs::path out = dir / ("mpi" + std::to_string(n) + ".png");
    std::string log;
    EXPECT_EQ(test::run_command(mpirun(n) + "render " + args + " --threads 1 -o '" + out.string() + "'", &log), 0) << log;
    if (log_out) *log_out = log;
    return read_png(out);
  }
};

const std::string kPhantom =
    "--phantom shepp-logan --phantom-size 40 --size 64x64 --azimuth 30 --elevation 20 --no-early-termination --preset ct-bone";

TEST(MpiRender, FixedMipIsoEqualTheSingleProcessRender) {
  Renders r;
  for (const std::string mode : {"fixed", "mip", "iso"}) {
    const std::string args = kPhantom + " --mode " + mode + (mode == "iso" ? " --no-skip-empty" : "");
    const Image8 whole = r.single(args);
    for (int n : kRanks) {
      const int lsb = max_lsb(whole, r.mpi(n, args));
      std::printf("%s, %d ranks: max difference %d LSB\n", mode.c_str(), n, lsb);
      EXPECT_LE(lsb, mode == "iso" ? 0 : 1) << mode << ", " << n << " ranks";
    }
  }
}

TEST(MpiRender, DasRestartedAtBrickFaces) {
  // The chain restarts at each face (brick.h); brick_render_test compares the loss with other
  // sampling changes. Here: one rank is the single render, more stay above 30 dB.
  Renders r;
  const std::string args = kPhantom + " --mode das";
  const Image8 whole = r.single(args);
  for (int n : {1, 2, 5, 8}) {
    const double db = psnr(whole, r.mpi(n, args));
    std::printf("das, %d ranks: PSNR %.1f dB\n", n, db);
    if (n == 1) {
      EXPECT_EQ(db, INFINITY);
    } else {
      EXPECT_GE(db, 30.0) << n << " ranks";
    }
  }
}

TEST(MpiRender, OracleCompositorAgreesAndRunsRepeatExactly) {
  Renders r;
  const std::string args = kPhantom + " --mode fixed";
  const Image8 direct = r.mpi(5, args), again = r.mpi(5, args), oracle = r.mpi(5, args + " --composite oracle");
  EXPECT_EQ(direct.pixels, again.pixels) << "the same run twice gives the same bytes";
  EXPECT_LE(max_lsb(direct, oracle), 1);
}

TEST(MpiRender, PartialReadsOfAnOddRawVolume) {
  // A 37 x 41 x 29 int16 raw file: each rank reads only its brick plus apron, and the image is
  // the single-process one.
  Renders r;
  const Volume whole = copy_box(make_shepp_logan(41), VoxelBox{{2, 0, 6}, {39, 41, 35}});
  const fs::path raw = r.dir / "odd.raw";
  write_raw(raw, whole);
  const std::string args = "'" + raw.string() + "' --size 64x64 --azimuth 200 --elevation -30 --no-early-termination";
  const Image8 single = r.single(args);
  std::string log;
  const Image8 parts = r.mpi(4, args + " --json", &log);
  EXPECT_LE(max_lsb(single, parts), 1);
  const nlohmann::json report = nlohmann::json::parse(log.substr(log.find('{')));
  EXPECT_EQ(report["load"], "partial-read");
  std::uint64_t read = 0;
  for (const auto& rank : report["per_rank"]) {
    const auto lo = rank["brick"]["lo"], hi = rank["brick"]["hi"];
    std::uint64_t stored = 2;  // bytes per voxel
    const std::int64_t dims[3] = {37, 41, 29};
    for (int a = 0; a < 3; ++a)
      stored *= std::uint64_t(std::min<std::int64_t>(dims[a], std::int64_t(hi[a]) + 2) - std::max<std::int64_t>(0, std::int64_t(lo[a]) - 2));
    EXPECT_EQ(rank["bytes_read"].get<std::uint64_t>(), stored) << "rank " << rank["rank"];
    read += rank["bytes_read"].get<std::uint64_t>();
  }
  EXPECT_LT(read, 2 * std::uint64_t(whole.bytes().size())) << "apron overhead stays small";
}

TEST(MpiRender, RealScanReadInPartAndScattered) {
  DASRAY_REQUIRE_SHARED_DATA(data);
  Renders r;
  // Explicit windows: the first-picture presets of non-HU data come from the whole volume's
  // histogram, which dasray-mpi's ranks do not have.
  const std::pair<fs::path, std::string> scans[] = {
      {data / "ct_tooth" / "tooth.nrrd", "--window 150 --level 175"},
      {data / "ct_head_vtk_headsq" / "slices" / "quarter.nhdr", "--window 2500 --level 1800"}};
  for (const auto& [scan, window] : scans) {
    if (!fs::exists(scan)) {
      std::printf("%s not found: skipped\n", scan.string().c_str());
      continue;
    }
    const std::string args = "'" + scan.string() + "' --size 64x64 --no-early-termination --mode fixed " + window;
    const Image8 whole = r.single(args);
    for (int n : {3, 8}) EXPECT_LE(max_lsb(whole, r.mpi(n, args)), 1) << scan << ", " << n << " ranks";
  }
}

TEST(MpiRender, BadInputFailsEveryRankWithOneLineAndNoOutput) {
  Renders r;
  const fs::path out = r.dir / "never.png";
  std::string log;
  const int rc = test::run_command(mpirun(3) + "render '" + (r.dir / "missing.raw").string() +
                                       "' --dims 8,8,8 --type int16 --threads 1 -o '" + out.string() + "'",
                                   &log);
  EXPECT_NE(rc, 0);
  EXPECT_FALSE(fs::exists(out));
  std::size_t lines = 0;
  for (std::size_t at = log.find("dasray-mpi:"); at != std::string::npos; at = log.find("dasray-mpi:", at + 1)) ++lines;
  EXPECT_EQ(lines, 1u) << log;
  // A raw file shorter than its layout says: every brick read fails.
  const fs::path short_raw = r.dir / "short.raw";
  std::ofstream(short_raw) << std::string(100, 'x');
  EXPECT_NE(test::run_command(mpirun(2) + "render '" + short_raw.string() + "' --dims 8,8,8 --type int16 -o '" +
                                  out.string() + "'", &log), 0);
  EXPECT_NE(log.find("holds 100 bytes"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace dasray
