// CurveZMQ key files: the Z85 check, the file format, the permission rules,
// writing a key pair, and reading an allowed-clients directory.
#include "viwid/io/curve_keys.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "viwid/io/temp_dir.h"

namespace viwid::io {
namespace {

// Two keys as zmq_curve_keypair made them (the RFC 26 example pair).
constexpr char kPublic[] = "Yne@$w-vo<fVvi]a<NY6T1ed:M$fCG*[IaLV{hID";
constexpr char kSecret[] = "D:)Q[IlAW!ahhC2ac:9*A}h:p?([4%wOTJ%JR%cs";

// A scratch directory with the key files a test writes into it.
class KeyDir {
 public:
  std::string Write(const std::string& name, const std::string& text, mode_t mode) const {
    const std::string p = dir_.path() + "/" + name;
    std::ofstream(p) << text;
    chmod(p.c_str(), mode);
    return p;
  }
  const std::string& path() const { return dir_.path(); }

 private:
  TempDir dir_{"viwid-keys-test-"};
};

TEST(CurveKeys, Z85KeysAreFortyCharactersOfTheAlphabetThatDecodeTo32Bytes) {
  EXPECT_TRUE(IsZ85Key(kPublic));
  EXPECT_TRUE(IsZ85Key(kSecret));
  EXPECT_FALSE(IsZ85Key(std::string(kPublic).substr(0, 39)));
  EXPECT_FALSE(IsZ85Key(std::string(kPublic) + "0"));
  EXPECT_FALSE(IsZ85Key(std::string(39, '0') + " "));   // space is not Z85
  EXPECT_FALSE(IsZ85Key(std::string(39, '0') + "\""));  // neither is '"'
  // "%nSc0" is 2^32 - 1, the largest 4-byte group; "%nSc1" would be 2^32.
  EXPECT_TRUE(IsZ85Key("%nSc0" + std::string(35, '0')));
  EXPECT_FALSE(IsZ85Key("%nSc1" + std::string(35, '0')));
  EXPECT_FALSE(IsZ85Key(std::string(35, '0') + "#####"));
}

TEST(CurveKeys, EncodesBinaryKeysAsTheZ85Spec) {
  // ZeroMQ RFC 32: 86 4F D2 6F B5 59 F7 5B encodes as "HelloWorld".
  const std::string eight = "\x86\x4F\xD2\x6F\xB5\x59\xF7\x5B";
  EXPECT_EQ(Z85EncodeKey(eight + eight + eight + eight),
            "HelloWorldHelloWorldHelloWorldHelloWorld");
  EXPECT_EQ(Z85EncodeKey(eight), "");
}

TEST(CurveKeys, ReadsTheKeyLineIgnoringCommentsAndBlankLines) {
  KeyDir d;
  std::string key, error;
  const std::string p =
      d.Write("a.key", "# comment\n\n  " + std::string(kPublic) + "  \r\n#\n", 0644);
  ASSERT_TRUE(ReadCurveKeyFile(p, KeyFileKind::kPublic, &key, &error)) << error;
  EXPECT_EQ(key, kPublic);
  // What keygen writes reads back.
  const std::string q =
      d.Write("b.secret", CurveKeyFileText(KeyFileKind::kSecret, "b", kSecret), 0600);
  ASSERT_TRUE(ReadCurveKeyFile(q, KeyFileKind::kSecret, &key, &error)) << error;
  EXPECT_EQ(key, kSecret);
}

TEST(CurveKeys, MalformedFilesAreRefusedNamingTheFile) {
  KeyDir d;
  std::string key, error;
  for (const std::string& text :
       {std::string("# only a comment\n"), std::string(kPublic) + "\n" + kSecret + "\n",
        std::string(kPublic).substr(0, 30) + "\n", std::string(5000, '#'),
        // Only ' ', '\t' and '\r' are trimmed (keys.py trims the same).
        std::string(kPublic) + "\v\n", "\f" + std::string(kPublic) + "\n"}) {
    const std::string p = d.Write("bad.key", text, 0644);
    EXPECT_FALSE(ReadCurveKeyFile(p, KeyFileKind::kPublic, &key, &error)) << text;
    EXPECT_NE(error.find(p), std::string::npos) << error;
  }
  EXPECT_FALSE(ReadCurveKeyFile(d.path() + "/missing.key", KeyFileKind::kPublic, &key, &error));
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  EXPECT_FALSE(ReadCurveKeyFile(d.path(), KeyFileKind::kPublic, &key, &error));
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
}

TEST(CurveKeys, SecretFilesMustBePrivateAndPublicFilesNotWritableByOthers) {
  KeyDir d;
  std::string key, error;
  const std::string text = std::string(kSecret) + "\n";
  for (mode_t ok : {0600, 0400}) {
    EXPECT_TRUE(ReadCurveKeyFile(d.Write("s", text, ok), KeyFileKind::kSecret, &key, &error))
        << std::oct << ok << ": " << error;
  }
  for (mode_t bad : {0640, 0604, 0660, 0644, 0610}) {
    EXPECT_FALSE(ReadCurveKeyFile(d.Write("s", text, bad), KeyFileKind::kSecret, &key, &error))
        << std::oct << bad;
    EXPECT_NE(error.find("group or other"), std::string::npos) << error;
    EXPECT_NE(error.find("chmod 600"), std::string::npos) << error;
  }
  EXPECT_TRUE(ReadCurveKeyFile(d.Write("p", text, 0644), KeyFileKind::kPublic, &key, &error));
  EXPECT_FALSE(ReadCurveKeyFile(d.Write("p", text, 0664), KeyFileKind::kPublic, &key, &error));
  EXPECT_FALSE(ReadCurveKeyFile(d.Write("p", text, 0646), KeyFileKind::kPublic, &key, &error));
}

TEST(CurveKeys, WritesAKeyPairWithItsModesAndNeverOverwritesWithoutForce) {
  KeyDir d;
  const std::string dir = d.path() + "/keys";
  // The modes must not depend on the umask: a strict one (077, which alone
  // would leave the public key 0600) must not narrow it. (umask 0 would prove
  // nothing: the files are created 0644 and 0600 and a umask only takes bits
  // away.)
  const mode_t old_umask = umask(077);
  std::vector<std::string> written;
  std::string error;
  ASSERT_TRUE(WriteCurveKeyPair(dir, "robot", kPublic, kSecret, false, &written, &error)) << error;
  umask(old_umask);
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[0], dir + "/robot.key");
  EXPECT_EQ(written[1], dir + "/robot.secret");
  struct stat st {};
  ASSERT_EQ(stat(written[0].c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  ASSERT_EQ(stat(written[1].c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::string key;
  ASSERT_TRUE(ReadCurveKeyFile(written[0], KeyFileKind::kPublic, &key, &error)) << error;
  EXPECT_EQ(key, kPublic);
  ASSERT_TRUE(ReadCurveKeyFile(written[1], KeyFileKind::kSecret, &key, &error)) << error;
  EXPECT_EQ(key, kSecret);

  // Again without force: refused, and the first pair stays as it was.
  EXPECT_FALSE(WriteCurveKeyPair(dir, "robot", kSecret, kPublic, false, &written, &error));
  EXPECT_NE(error.find("--force"), std::string::npos) << error;
  ASSERT_TRUE(ReadCurveKeyFile(dir + "/robot.key", KeyFileKind::kPublic, &key, &error));
  EXPECT_EQ(key, kPublic);
  // Only the secret left: still refused (a pair is never half replaced).
  unlink((dir + "/robot.key").c_str());
  EXPECT_FALSE(WriteCurveKeyPair(dir, "robot", kSecret, kPublic, false, &written, &error));
  // With force: replaced.
  ASSERT_TRUE(WriteCurveKeyPair(dir, "robot", kSecret, kPublic, true, &written, &error)) << error;
  ASSERT_TRUE(ReadCurveKeyFile(dir + "/robot.key", KeyFileKind::kPublic, &key, &error));
  EXPECT_EQ(key, kSecret);

  for (const char* bad : {"", ".hidden", "a/b", "a b", "../x"}) {
    EXPECT_FALSE(WriteCurveKeyPair(dir, bad, kPublic, kSecret, true, &written, &error)) << bad;
  }
}

TEST(CurveKeys, AllowedClientsAreTheKeyFilesOfTheDirectory) {
  KeyDir d;
  chmod(d.path().c_str(), 0755);
  d.Write("base.key", std::string(kPublic) + "\n", 0644);
  d.Write("laptop.key", std::string(kSecret) + "\n", 0644);   // any valid key
  d.Write(".hidden.key", "not even a key", 0644);             // skipped
  d.Write("notes.txt", "not a key", 0644);                    // skipped
  d.Write("base.secret", std::string(kSecret) + "\n", 0600);  // skipped
  AllowedClientKeys keys;
  std::string error;
  ASSERT_TRUE(ReadAllowedClientKeys(d.path(), &keys, &error)) << error;
  EXPECT_TRUE(keys.problems.empty());
  ASSERT_EQ(keys.name_by_key.size(), 2u);
  EXPECT_EQ(keys.name_by_key.at(kPublic), "base");
  EXPECT_EQ(keys.name_by_key.at(kSecret), "laptop");

  // A broken file is reported and lets nobody in; the others still count.
  d.Write("broken.key", "garbage\n", 0644);
  d.Write("shared.key", std::string(kPublic) + "\n", 0666);
  ASSERT_TRUE(ReadAllowedClientKeys(d.path(), &keys, &error)) << error;
  EXPECT_EQ(keys.problems.size(), 2u);
  EXPECT_EQ(keys.name_by_key.size(), 2u);

  // A directory others may write to could be used to add a key: refused whole.
  chmod(d.path().c_str(), 0777);
  EXPECT_FALSE(ReadAllowedClientKeys(d.path(), &keys, &error));
  EXPECT_NE(error.find("writable by group or other"), std::string::npos) << error;
  chmod(d.path().c_str(), 0755);
  EXPECT_FALSE(ReadAllowedClientKeys(d.path() + "/base.key", &keys, &error));
  EXPECT_FALSE(ReadAllowedClientKeys(d.path() + "/none", &keys, &error));
}

// The ZAP handler reads the directory at every connection attempt: an entry
// that is not a regular file must be a counted problem, never a read that
// waits (a FIFO opened without O_NONBLOCK blocks until a writer comes, and
// with it every later authentication and the daemon's shutdown).
TEST(CurveKeys, EntriesThatAreNotRegularFilesAreRefusedWithoutBlocking) {
  KeyDir d;
  chmod(d.path().c_str(), 0755);
  d.Write("base.key", std::string(kPublic) + "\n", 0644);
  ASSERT_EQ(mkfifo((d.path() + "/pipe.key").c_str(), 0644), 0);
  ASSERT_EQ(mkdir((d.path() + "/sub.key").c_str(), 0755), 0);
  ASSERT_EQ(symlink("missing", (d.path() + "/dangling.key").c_str()), 0);
  alarm(10);  // a blocked open fails the test (SIGALRM) instead of hanging it
  AllowedClientKeys keys;
  std::string error;
  ASSERT_TRUE(ReadAllowedClientKeys(d.path(), &keys, &error)) << error;
  std::string key;
  EXPECT_FALSE(ReadCurveKeyFile(d.path() + "/pipe.key", KeyFileKind::kPublic, &key, &error));
  alarm(0);
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
  EXPECT_EQ(keys.problems.size(), 3u);
  ASSERT_EQ(keys.name_by_key.size(), 1u);
  EXPECT_EQ(keys.name_by_key.at(kPublic), "base");
}

}  // namespace
}  // namespace viwid::io
