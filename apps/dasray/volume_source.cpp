#include "volume_source.h"

#include "dasray/error.h"
#include "dasray/phantom.h"

namespace dasray::cli {

void VolumeSource::add_options(CLI::App& command) {
  command.add_option("input", input, "Volume file (.nrrd .nhdr .mhd .mha, or raw with --dims/--type or a .json sidecar)");
  command.add_option("--phantom", phantom, "Built-in volume instead of a file: shepp-logan, marschner-lobb, sphere");
  command.add_option("--phantom-size", phantom_size, "Phantom edge length in voxels")->check(CLI::Range(2, 1024));
  command.add_option("--dims", raw_dims, "Raw input: X,Y,Z")->delimiter(',')->expected(3);
  command.add_option("--type", raw_type, "Raw input: uint8, uint16, int16 or float32");
  command.add_option("--spacing", raw_spacing, "Raw input: spacing in mm, X,Y,Z")->delimiter(',')->expected(3);
  command.add_option("--endian", raw_endian, "Raw input: little or big")->check(CLI::IsMember({"little", "big"}));
  command.add_option("--header-bytes", raw_header_bytes, "Raw input: bytes to skip before the voxels");
}

Volume VolumeSource::load() const {
  if (input.empty() == phantom.empty())
    throw Error(ErrorKind::argument, "give either an input file or --phantom NAME (not both)");
  if (!phantom.empty()) return make_phantom(phantom, phantom_size);
  std::optional<RawLayout> layout;
  if (!raw_dims.empty() || !raw_type.empty()) {
    if (raw_dims.size() != 3 || raw_type.empty())
      throw Error(ErrorKind::argument, "a raw input needs both --dims X,Y,Z and --type");
    RawLayout l;
    l.dims = {raw_dims[0], raw_dims[1], raw_dims[2]};
    l.type = parse_scalar_type(raw_type);
    if (!raw_spacing.empty()) l.spacing_mm = {raw_spacing[0], raw_spacing[1], raw_spacing[2]};
    l.endian = raw_endian == "big" ? Endian::big : Endian::little;
    l.header_bytes = raw_header_bytes;
    layout = l;
  }
  return read_volume(input, layout);
}

}  // namespace dasray::cli
