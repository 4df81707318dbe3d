// Writes the seed corpora for the fuzz harnesses: tiny synthetic volumes in every format, made
// with the library's writers, GDCM, niftilib (write_nifti), libarchive and zlib. The seeds are
// committed under fuzz/corpus/; this regenerates them:  fuzz_make_seeds fuzz/corpus
#include <archive.h>
#include <archive_entry.h>
#include <gdcm-3.0/gdcmImageChangeTransferSyntax.h>
#include <gdcm-3.0/gdcmImageWriter.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dasray/error.h"
#include "dasray/io.h"
#include "dasray/io_medical.h"

namespace fs = std::filesystem;
using namespace dasray;

namespace {

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const fs::path& path, const std::string& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

// A 4 x 3 x 2 volume with distinct values (an asymmetric ramp) of the given type.
Volume tiny(ScalarType type, double base = 0) {
  Volume v({4, 3, 2}, type, {0.7, 0.6, 1.5}, {-10, 5, 20});
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) v.set_value(i, j, k, base + i + 4 * j + 12 * k);
  v.update_range();
  return v;
}

std::string voxels(const std::vector<std::uint16_t>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * 2);
}

std::string zlib_compress(const std::string& data) {
  uLongf size = compressBound(static_cast<uLong>(data.size()));
  std::string out(size, '\0');
  compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(data.data()),
            static_cast<uLong>(data.size()), 9);
  out.resize(size);
  return out;
}

void raw_sidecar_seeds(const fs::path& dir) {
  put(dir / "basic.json", R"({"dims":[4,3,2],"type":"int16","spacing":[0.7,0.6,1.5],"endian":"little","header_bytes":0,"origin":[0,0,0]})");
  put(dir / "big.json", R"({"dims":[1,1,1],"type":"float32","endian":"big"})");
  put(dir / "minimal.json", R"({"dims":[8,8,8],"type":"uint8"})");
  // Readable as its own raw data: header_bytes skips all but the closing brace, dims 1 x 1 x 1.
  std::string text;
  for (std::size_t skip = 40; text.size() != skip + 1; skip = text.size() - 1)
    text = R"({"dims":[1,1,1],"type":"uint8","header_bytes":)" + std::to_string(skip) + "}";
  put(dir / "self.json", text);
}

void nrrd_seeds(const fs::path& dir, const fs::path& scratch) {
  const ScalarType types[] = {ScalarType::uint8, ScalarType::uint16, ScalarType::int16, ScalarType::float32};
  for (ScalarType type : types) {
    const std::string name(scalar_name(type));
    write_nrrd(scratch / "a.nrrd", tiny(type), false);
    put(dir / (name + ".nrrd"), slurp(scratch / "a.nrrd"));
  }
  write_nrrd(scratch / "g.nrrd", tiny(ScalarType::int16, -1000), true);
  put(dir / "gzip.nrrd", slurp(scratch / "g.nrrd"));
  const std::vector<std::uint16_t> v = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  put(dir / "big_endian_spacings.nrrd",
      "NRRD0004\n# comment\ntype: ushort\ndimension: 3\nsizes: 2 3 2\nendian: big\nencoding: raw\n"
      "spacings: 1 1 2.5\nkey:=value\n\n" + voxels(v));
  put(dir / "ras_directions.nrrd",
      "NRRD0005\ntype: short\ndimension: 3\nspace: right-anterior-superior\nsizes: 3 2 2\n"
      "space directions: (0,1,0) (-1,0,0) (0,0,1.5)\nspace origin: (1,2,3)\nendian: little\nencoding: raw\n"
      "byte skip: -1\nline skip: 0\n\n" + voxels(v));
}

void metaimage_seeds(const fs::path& dir) {
  const std::vector<std::uint16_t> v = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const std::string common = "ObjectType = Image\nNDims = 3\nBinaryData = True\n";
  put(dir / "ushort.mha", common + "BinaryDataByteOrderMSB = False\nDimSize = 2 3 2\nElementSpacing = 0.5 0.5 2\n"
                                   "Offset = -1 -2 -3\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nElementType = MET_USHORT\n"
                                   "ElementDataFile = LOCAL\n" + voxels(v));
  put(dir / "msb_short.mha", common + "ElementByteOrderMSB = True\nDimSize = 3 2 2\nElementSize = 1 1 1\n"
                                      "Orientation = 0 1 0 -1 0 0 0 0 1\nElementType = MET_SHORT\nHeaderSize = -1\n"
                                      "ElementDataFile = LOCAL\n" + voxels(v));
  const std::string packed = zlib_compress(voxels(v));
  put(dir / "zlib.mha", common + "CompressedData = True\nCompressedDataSize = " + std::to_string(packed.size()) +
                            "\nDimSize = 2 3 2\nElementType = MET_USHORT\nElementNumberOfChannels = 1\n"
                            "ElementDataFile = LOCAL\n" + packed);
  const std::string bytes(24, '\x7f');
  put(dir / "uchar.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + bytes);
  const std::vector<float> f(8, 1.5f);
  put(dir / "float.mha", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" +
                             std::string(reinterpret_cast<const char*>(f.data()), f.size() * 4));
}

void nifti_seeds(const fs::path& dir, const fs::path& gz_dir, const fs::path& scratch) {
  const ScalarType types[] = {ScalarType::uint8, ScalarType::uint16, ScalarType::int16, ScalarType::float32};
  for (int version : {1, 2})
    for (ScalarType type : types) {
      const std::string name = "v" + std::to_string(version) + "_" + std::string(scalar_name(type));
      write_nifti(scratch / "a.nii", tiny(type, type == ScalarType::int16 ? -500 : 0), version);
      put(dir / (name + ".nii"), slurp(scratch / "a.nii"));
      put(gz_dir / (name + ".nii"), slurp(scratch / "a.nii"));  // compressed by the harness
    }
  write_nifti(scratch / "b.nii.gz", tiny(ScalarType::int16, -1000), 1);
  put(gz_dir / "int16.nii.gz", slurp(scratch / "b.nii.gz"));
}

void dicom_seed(const fs::path& path, gdcm::PixelFormat::ScalarType scalar, bool monochrome1, unsigned frames,
                double slope, double intercept, gdcm::TransferSyntax::TSType syntax) {
  gdcm::ImageWriter writer;
  gdcm::Image& image = writer.GetImage();
  image.SetNumberOfDimensions(3);
  const double origin[3] = {-10, 5, 20};
  image.SetOrigin(origin);
  image.SetNumberOfDimensions(frames > 1 ? 3 : 2);
  image.SetDimension(0, 4);
  image.SetDimension(1, 3);
  if (frames > 1) image.SetDimension(2, frames);
  gdcm::PixelFormat pf(scalar);
  image.SetPixelFormat(pf);
  image.SetPhotometricInterpretation(monochrome1 ? gdcm::PhotometricInterpretation::MONOCHROME1
                                                 : gdcm::PhotometricInterpretation::MONOCHROME2);
  image.SetSpacing(0, 0.7);
  image.SetSpacing(1, 0.6);
  image.SetSpacing(2, 1.5);
  const double cosines[6] = {1, 0, 0, 0, 1, 0};
  image.SetDirectionCosines(cosines);
  image.SetSlope(slope);
  image.SetIntercept(intercept);
  image.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  const std::size_t count = 4 * 3 * frames, bytes = count * pf.GetPixelSize();
  std::vector<char> pixels(bytes);
  for (std::size_t i = 0; i < bytes; ++i) pixels[i] = static_cast<char>(i * 7 + 1);
  gdcm::DataElement pixel_data(gdcm::Tag(0x7fe0, 0x0010));
  pixel_data.SetByteValue(pixels.data(), static_cast<uint32_t>(pixels.size()));
  image.SetDataElement(pixel_data);
  gdcm::ImageChangeTransferSyntax change;
  if (syntax != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
    change.SetTransferSyntax(syntax);
    change.SetInput(image);
    if (!change.Change()) throw Error(ErrorKind::io, "GDCM cannot encode " + path.string());
    writer.SetImage(change.GetOutput());
  }
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  const auto text = [&](const gdcm::Tag& tag, std::string value, gdcm::VR vr) {
    gdcm::DataElement de(tag);
    de.SetVR(vr);
    if (value.size() % 2) value += (vr == gdcm::VR::UI ? '\0' : ' ');
    de.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
    ds.Replace(de);
  };
  text(gdcm::Tag(0x0008, 0x0016), "1.2.840.10008.5.1.4.1.1.2", gdcm::VR::UI);
  text(gdcm::Tag(0x0008, 0x0060), "CT", gdcm::VR::CS);
  text(gdcm::Tag(0x0008, 0x103e), "seed", gdcm::VR::LO);
  text(gdcm::Tag(0x0020, 0x000e), "1.2.826.0.1.3680043.2.1125.7", gdcm::VR::UI);
  text(gdcm::Tag(0x0020, 0x0013), "1", gdcm::VR::IS);
  text(gdcm::Tag(0x0028, 0x1050), "40", gdcm::VR::DS);
  text(gdcm::Tag(0x0028, 0x1051), "400", gdcm::VR::DS);
  writer.SetFileName(path.c_str());
  if (!writer.Write()) throw Error(ErrorKind::io, "GDCM cannot write " + path.string());
}

void dicom_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  using PF = gdcm::PixelFormat;
  using TS = gdcm::TransferSyntax;
  dicom_seed(dir / "u16.dcm", PF::UINT16, false, 1, 1, 0, TS::ExplicitVRLittleEndian);
  dicom_seed(dir / "i16_ct.dcm", PF::INT16, false, 1, 1, -1024, TS::ExplicitVRLittleEndian);
  dicom_seed(dir / "u8_mono1.dcm", PF::UINT8, true, 1, 2, 0, TS::ExplicitVRLittleEndian);
  dicom_seed(dir / "multiframe.dcm", PF::INT16, false, 3, 1, 0, TS::ExplicitVRLittleEndian);
  dicom_seed(dir / "implicit.dcm", PF::UINT16, false, 1, 1, 0, TS::ImplicitVRLittleEndian);
  dicom_seed(dir / "rle.dcm", PF::INT16, false, 2, 1, 0, TS::RLELossless);
  dicom_seed(dir / "jpegls.dcm", PF::UINT16, false, 1, 1, 0, TS::JPEGLSLossless);
}

std::string plist(const std::string& dtype, const std::string& shape) {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<plist version="1.0"><dict>
<key>matrix</key><dict><key>dtype</key><string>)" + dtype +
         R"(</string><key>filename</key><string>matrix.dat</string><key>shape</key><array>)" + shape +
         R"(</array></dict>
<key>modality</key><string>CT</string><key>name</key><string>seed</string>
<key>spacing</key><array><real>0.5</real><real>0.75</real><integer>2</integer></array>
<key>window_level</key><real>40.0</real><key>window_width</key><real>350.0</real>
<key>orientation</key><string>AXIAL</string>
</dict></plist>)";
}

void write_tar_gz(const fs::path& path, const std::vector<std::pair<std::string, std::string>>& entries) {
  archive* a = archive_write_new();
  archive_write_add_filter_gzip(a);
  archive_write_set_format_pax_restricted(a);
  if (archive_write_open_filename(a, path.c_str()) != ARCHIVE_OK) throw Error(ErrorKind::io, "cannot write " + path.string());
  for (const auto& [name, body] : entries) {
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, name.c_str());
    archive_entry_set_size(e, static_cast<la_int64_t>(body.size()));
    archive_entry_set_filetype(e, AE_IFREG);
    archive_entry_set_perm(e, 0644);
    archive_write_header(a, e);
    archive_write_data(a, body.data(), body.size());
    archive_entry_free(e);
  }
  archive_write_close(a);
  archive_write_free(a);
}

void inv3_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  const std::string shape = "<integer>2</integer><integer>3</integer><integer>4</integer>";
  const std::string i16(48, '\x01'), u8(24, '\x02'), f64(24 * 8, '\0');
  // The harness packs "PLIST\n--matrix--\nMATRIX" into a tar itself.
  put(dir / "int16.txt", plist("int16", shape) + "\n--matrix--\n" + i16);
  put(dir / "uint8_be.txt", plist(">uint16", shape) + "\n--matrix--\n" + i16);
  put(dir / "float64.txt", plist("<f8", shape) + "\n--matrix--\n" + f64);
  put(dir / "int8.txt", plist("int8", shape) + "\n--matrix--\n" + u8);
  put(dir / "no_matrix.txt", plist("uint8", shape));
  // Whole .inv3 files (gzip'd tar), either entry order.
  write_tar_gz(dir / "project.inv3", {{"tmp/main.plist", plist("int16", shape)}, {"tmp/matrix.dat", i16}});
  write_tar_gz(dir / "matrix_first.inv3", {{"tmp/matrix.dat", u8}, {"tmp/main.plist", plist("uint8", shape)}});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path scratch = fs::temp_directory_path() / ("dasray-seeds-" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  try {
    raw_sidecar_seeds(out / "raw_sidecar");
    nrrd_seeds(out / "nrrd", scratch);
    metaimage_seeds(out / "metaimage");
    nifti_seeds(out / "nifti", out / "nifti_gz", scratch);
    dicom_seeds(out / "dicom");
    inv3_seeds(out / "inv3");
  } catch (const Error& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  fs::remove_all(scratch);
  return 0;
}
