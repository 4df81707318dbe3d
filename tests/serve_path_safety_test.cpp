// The file picker's guard: ../, absolute paths and symlinks out of --root are refused; what is
// inside is resolved and listed.
#include <gtest/gtest.h>

#include <fstream>

#include "dasray/error.h"
#include "path_safety.h"
#include "test_support.h"

using namespace dasray;
using namespace dasray::serve;
namespace fs = std::filesystem;

namespace {

struct Tree {
  fs::path base = test::temp_dir();
  fs::path root = base / "root";
  fs::path outside = base / "outside";
  Tree() {
    fs::create_directories(root / "ct" / "series");
    fs::create_directories(outside);
    std::ofstream(root / "head.nii.gz") << "x";
    std::ofstream(root / "ct" / "scan.nrrd") << "x";
    std::ofstream(root / "ct" / "series" / "1.dcm") << "x";
    std::ofstream(root / "ct" / "series" / "2.dcm") << "x";
    std::ofstream(root / "notes.txt") << "x";
    std::ofstream(outside / "secret.nii") << "x";
    fs::create_symlink(outside, root / "escape");                   // a folder link out of root
    fs::create_symlink(outside / "secret.nii", root / "link.nii");  // a file link out of root
    fs::create_symlink(root / "head.nii.gz", root / "inside.nii.gz");
  }
};

void expect_refused(const fs::path& root, const std::string& rel, const std::string& why) {
  try {
    resolve_under_root(root, rel);
    ADD_FAILURE() << "'" << rel << "' was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::argument);
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(PathSafety, ResolvesPathsInsideRoot) {
  const Tree t;
  EXPECT_EQ(resolve_under_root(t.root, "ct/scan.nrrd"), fs::canonical(t.root / "ct" / "scan.nrrd"));
  EXPECT_EQ(resolve_under_root(t.root, "ct/../head.nii.gz"), fs::canonical(t.root / "head.nii.gz"));
  EXPECT_EQ(resolve_under_root(t.root, "inside.nii.gz"), fs::canonical(t.root / "head.nii.gz"));
  EXPECT_EQ(resolve_under_root(t.root, "not/there.nii"), fs::weakly_canonical(t.root) / "not" / "there.nii");
}

TEST(PathSafety, RefusesTraversalAbsolutePathsAndEscapingSymlinks) {
  const Tree t;
  expect_refused(t.root, "../outside/secret.nii", "outside --root");
  expect_refused(t.root, "ct/../../outside/secret.nii", "outside --root");
  expect_refused(t.root, "..", "outside --root");
  expect_refused(t.root, (t.outside / "secret.nii").string(), "absolute");
  expect_refused(t.root, "/etc/passwd", "absolute");
  expect_refused(t.root, "escape/secret.nii", "outside --root");
  expect_refused(t.root, "link.nii", "outside --root");
  expect_refused(t.root, "", "empty");
  expect_refused(t.root, std::string("a\0b", 3), "NUL");
  // A sibling whose name starts like root is not inside it.
  fs::create_directories(t.base / "root2");
  expect_refused(t.root, "../root2", "outside --root");
}

TEST(PathSafety, ListsVolumesAndDicomFoldersOnlyInsideRoot) {
  const Tree t;
  std::vector<std::string> paths;
  for (const ScanEntry& e : list_scans(t.root)) paths.push_back(e.path + ":" + e.kind);
  const std::vector<std::string> expected{"ct/scan.nrrd:file", "ct/series:dicom", "head.nii.gz:file",
                                          "inside.nii.gz:file"};
  EXPECT_EQ(paths, expected);
  EXPECT_TRUE(list_scans(t.base / "missing").empty());
}
