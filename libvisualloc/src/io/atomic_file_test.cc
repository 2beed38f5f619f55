// writeFileAtomically / readWholeFile / fileExists: the output is complete
// or absent, never half-written; errors name the path.
#include "visualloc/io/atomic_file.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"

namespace visualloc {
namespace {

const std::string kTmp = VISUALLOC_TEST_TMP "/io_atomic";

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::mkdir(VISUALLOC_TEST_TMP, 0755);
    ::mkdir(kTmp.c_str(), 0755);
  }
  // Names in kTmp that start with `prefix` (the output and any tmp file).
  static int countFilesStartingWith(const std::string& prefix) {
    int n = 0;
    DIR* d = ::opendir(kTmp.c_str());
    while (dirent* e = ::readdir(d)) n += std::string(e->d_name).rfind(prefix, 0) == 0;
    ::closedir(d);
    return n;
  }
};

TEST_F(AtomicFileTest, WritesReplacesAndLeavesNoTmpFile) {
  const std::string path = kTmp + "/out.txt";
  writeFileAtomically(path, "first");
  EXPECT_EQ(readWholeFile(path), "first");
  std::string big(3 << 20, 'x');  // several write() calls
  big[12345] = '\0';              // binary content survives
  writeFileAtomically(path, big);
  EXPECT_EQ(readWholeFile(path), big);
  writeFileAtomically(path, "");
  EXPECT_EQ(readWholeFile(path), "");
  EXPECT_TRUE(fileExists(path));
  EXPECT_EQ(countFilesStartingWith("out.txt"), 1);  // no out.txt.tmp.* left
}

TEST_F(AtomicFileTest, MissingFolderIsAnErrorNamingThePath) {
  const std::string path = kTmp + "/no_such_folder/out.txt";
  try {
    writeFileAtomically(path, "x");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST_F(AtomicFileTest, FolderAsOutputOrInputIsAnError) {
  EXPECT_THROW(writeFileAtomically(kTmp, "x"), InputError);
  EXPECT_THROW(readWholeFile(kTmp), InputError);
  EXPECT_FALSE(fileExists(kTmp));
  EXPECT_TRUE(directoryExists(kTmp));
  EXPECT_FALSE(fileExists(kTmp + "/never_written"));
  try {
    readWholeFile(kTmp + "/never_written");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kTmp + "/never_written");
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST_F(AtomicFileTest, RelativePathInTheCurrentFolder) {
  ASSERT_EQ(::chdir(kTmp.c_str()), 0);
  writeFileAtomically("relative.txt", "here");
  EXPECT_EQ(readWholeFile(kTmp + "/relative.txt"), "here");
}

}  // namespace
}  // namespace visualloc
