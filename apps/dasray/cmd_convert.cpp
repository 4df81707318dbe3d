// dasray convert: read any supported volume (optionally --resample it) and write it as NRRD
// (gzip'd), NIfTI-1 or raw + JSON sidecar, chosen by the output's extension.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "dasray/io.h"
#include "dasray/io_medical.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

struct ConvertOptions {
  VolumeSource source;
  std::string output;
};

int run_convert(const ConvertOptions& o) {
  const Volume volume = o.source.load();
  const std::filesystem::path out(o.output);
  const std::string name = out.filename().string();
  const auto ends_with = [&](const char* suffix) {
    const std::string s(suffix);
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  if (ends_with(".nrrd")) write_nrrd(out, volume);
  else if (ends_with(".nii") || ends_with(".nii.gz")) write_nifti(out, volume);
  else if (ends_with(".raw")) write_raw(out, volume);
  else throw Error(ErrorKind::argument, "output " + o.output + ": expected a .nrrd, .nii, .nii.gz or .raw name");
  const Dims d = volume.dims();
  std::printf("wrote %s (%lld x %lld x %lld %s)\n", o.output.c_str(), static_cast<long long>(d.x),
              static_cast<long long>(d.y), static_cast<long long>(d.z), std::string(scalar_name(volume.type())).c_str());
  return 0;
}

}  // namespace

void add_convert_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "Write a volume as NRRD, NIfTI or raw (optionally resampled)");
  o->source.add_options(*cmd);
  cmd->add_option("-o,--output", o->output, "Output: .nrrd (gzip), .nii/.nii.gz or .raw (+ .json sidecar)")->required();
  cmd->callback([o, &action] { action = [o] { return run_convert(*o); }; });
}

}  // namespace dasray::cli
