// CURVE key files: a written keypair is a real one, its secret is 0600, nothing is overwritten, and every bad
// key file stops with one line naming the file.
#include "common/net/curve.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zmq.h>

#include <fstream>
#include <set>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "tests/testing/test_support.h"

namespace lightcap::net {
namespace {

using lightcap::testing::ErrorOf;

mode_t ModeOf(const std::filesystem::path& path) {
  struct stat st {};
  EXPECT_EQ(stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 0777;
}

void WriteFile(const std::filesystem::path& path, const std::string& text, mode_t mode) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
  ASSERT_EQ(chmod(path.c_str(), mode), 0);
}

TEST(CurveKeys, WrittenKeypairRoundTripsAndItsPublicKeyIsTheSecretsOwn) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const CurveKeypair keys = WriteCurveKeypair(dir / "unit");
  ASSERT_EQ(keys.public_z85.size(), kZ85KeyChars);
  ASSERT_EQ(keys.secret_z85.size(), kZ85KeyChars);
  EXPECT_EQ(ReadTextFile(dir / "unit.key"), keys.secret_z85 + "\n");
  EXPECT_EQ(ReadTextFile(dir / "unit.pub"), keys.public_z85 + "\n");
  EXPECT_EQ(ReadCurveKey(dir / "unit.key", CurveKeyKind::kSecret), keys.secret_z85);
  EXPECT_EQ(ReadCurveKey(dir / "unit.pub", CurveKeyKind::kPublic), keys.public_z85);
  // libzmq itself derives the written public key from the written secret one.
  char derived[kZ85KeyChars + 1];
  ASSERT_EQ(zmq_curve_public(derived, keys.secret_z85.c_str()), 0);
  EXPECT_EQ(std::string(derived), keys.public_z85);
  EXPECT_EQ(CurvePublicKey(keys.secret_z85), keys.public_z85);
}

TEST(CurveKeys, SecretIs0600PublicIs0644WhateverTheUmask) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const mode_t old_mask = umask(0);  // the most permissive: a 0666 default would leak the secret
  WriteCurveKeypair(dir / "a");
  umask(077);  // the strictest: the public key is still readable by all
  WriteCurveKeypair(dir / "b");
  umask(old_mask);
  for (const char* name : {"a", "b"}) {
    EXPECT_EQ(ModeOf(dir / (std::string(name) + ".key")), 0600u) << name;
    EXPECT_EQ(ModeOf(dir / (std::string(name) + ".pub")), 0644u) << name;
  }
}

TEST(CurveKeys, EveryKeypairIsNew) {
  std::set<std::string> secrets, publics;
  for (int i = 0; i < 16; ++i) {
    const CurveKeypair k = GenerateCurveKeypair();
    secrets.insert(k.secret_z85);
    publics.insert(k.public_z85);
  }
  EXPECT_EQ(secrets.size(), 16u);
  EXPECT_EQ(publics.size(), 16u);
}

TEST(CurveKeys, NeverOverwritesAndWritesNothingWhenEitherFileExists) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const CurveKeypair first = WriteCurveKeypair(dir / "unit");
  EXPECT_EQ(ErrorOf([&] { WriteCurveKeypair(dir / "unit"); }),
            (dir / "unit.key").string() + ": exists already; not overwriting a key");
  EXPECT_EQ(ReadCurveKey(dir / "unit.key", CurveKeyKind::kSecret), first.secret_z85);
  EXPECT_EQ(ReadCurveKey(dir / "unit.pub", CurveKeyKind::kPublic), first.public_z85);
  // Only the .pub exists: refused before the .key is made.
  WriteFile(dir / "other.pub", "x\n", 0644);
  EXPECT_EQ(ErrorOf([&] { WriteCurveKeypair(dir / "other"); }),
            (dir / "other.pub").string() + ": exists already; not overwriting a key");
  EXPECT_FALSE(std::filesystem::exists(dir / "other.key"));
}

TEST(CurveKeys, AFolderThatCannotBeWrittenNamesTheFileAndLeavesNoHalfKeypair) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const std::string error = ErrorOf([&] { WriteCurveKeypair(dir / "no-such-folder" / "unit"); });
  EXPECT_EQ(error,
            (dir / "no-such-folder" / "unit.key").string() + ": cannot write the key file: No such file or directory");
  EXPECT_FALSE(std::filesystem::exists(dir / "no-such-folder"));
}

// Each bad key file: the exact one-line message, naming the file.
TEST(CurveKeys, ABadKeyFileGivesOneLineNamingTheFile) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const CurveKeypair good = WriteCurveKeypair(dir / "good");
  const std::string expected_z85 =
      ":1: expected one 40-character Z85 CURVE key (make keys with lightcap-edge --make-keys)";
  struct Case {
    const char* name;
    std::string text;
  };
  const Case cases[] = {
      {"short.pub", "too-short\n"},
      {"empty.pub", ""},
      {"long.pub", good.public_z85 + "x\n"},
      {"two.pub", good.public_z85 + "\n" + good.public_z85 + "\n"},
      {"quote.pub", good.public_z85.substr(0, 39) + "\"\n"},  // '"' is not Z85
      {"space.pub", " " + good.public_z85.substr(1) + "\n"},  // nor is a space
      {"nul.pub", good.public_z85.substr(0, 20) + std::string(1, '\0') + good.public_z85.substr(21) + "\n"},
  };
  for (const Case& c : cases) {
    WriteFile(dir / c.name, c.text, 0644);
    const std::string error = ErrorOf([&] { ReadCurveKey(dir / c.name, CurveKeyKind::kPublic); });
    EXPECT_EQ(error, (dir / c.name).string() + expected_z85) << c.name;
    EXPECT_EQ(error.find('\n'), std::string::npos) << c.name;
  }
  // A trailing newline, CRLF or blank space after the key is fine.
  WriteFile(dir / "crlf.pub", good.public_z85 + "\r\n  \n", 0644);
  EXPECT_EQ(ReadCurveKey(dir / "crlf.pub", CurveKeyKind::kPublic), good.public_z85);
  WriteFile(dir / "bare.pub", good.public_z85, 0644);
  EXPECT_EQ(ReadCurveKey(dir / "bare.pub", CurveKeyKind::kPublic), good.public_z85);

  EXPECT_EQ(ErrorOf([&] { ReadCurveKey(dir / "missing.pub", CurveKeyKind::kPublic); }),
            (dir / "missing.pub").string() + ": cannot read the CURVE key file: No such file or directory");
}

TEST(CurveKeys, ASecretKeyOthersCanReadIsRefusedAPublicOneIsNot) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const CurveKeypair keys = WriteCurveKeypair(dir / "unit");
  for (const mode_t mode : {0640, 0604, 0660, 0700 | 0010}) {
    ASSERT_EQ(chmod((dir / "unit.key").c_str(), mode), 0);
    EXPECT_EQ(ErrorOf([&] { ReadCurveKey(dir / "unit.key", CurveKeyKind::kSecret); }),
              (dir / "unit.key").string() + ": the secret key is accessible by group or others (chmod 600 it)")
        << std::oct << mode;
  }
  ASSERT_EQ(chmod((dir / "unit.key").c_str(), 0400), 0);
  EXPECT_EQ(ReadCurveKey(dir / "unit.key", CurveKeyKind::kSecret), keys.secret_z85);
  EXPECT_EQ(ReadCurveKey(dir / "unit.pub", CurveKeyKind::kPublic), keys.public_z85);  // 0644
}

TEST(CurveKeys, CurvePublicKeyRefusesWhatIsNoKey) {
  EXPECT_EQ(ErrorOf([] { CurvePublicKey("too-short"); }), "not a 40-character Z85 CURVE secret key");
  EXPECT_EQ(ErrorOf([] { CurvePublicKey(std::string(39, 'a') + "\""); }), "not a 40-character Z85 CURVE secret key");
}

}  // namespace
}  // namespace lightcap::net
