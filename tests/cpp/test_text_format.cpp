// The plain-text readers (seapkm/io/text_format.hpp) on hostile input: the messages of the
// documented std::runtime_error never carry a file's raw bytes (findings of the fuzz harnesses,
// tests/fuzz; docs/reliability.md), limb names must be UTF-8, declared counts allocate nothing
// before the data is there, and the stream and file readers agree.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "seapkm/io/text_format.hpp"

using namespace seapkm;

namespace {

std::string model_error(const std::string& text) {
  std::istringstream in(text);
  try {
    read_model_text(in, "m.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string samples_error(const std::string& text) {
  std::istringstream in(text);
  try {
    read_task_samples_text(in, "s.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool ascii_only(const std::string& s) {
  for (char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) return false;
  return true;
}

// a model text up to its first limb's name
const std::string kHead =
    "seapkm_model 2\ngravity 0 0 -9.81\nplatform_home 1 0 0 0 1 0 0 0 1 0 0 0.5\n"
    "platform_body 1 0 0 0 0.01 0 0 0 0.01 0 0 0 0.01\ntask 1 2\nlimbs 1\nlimb ";

}  // namespace

TEST(TextFormat, TokensThatAreNotTextAreShownEscaped) {
  const std::string msg = model_error("seapkm_model 2 gravity 0 0 \x85\xff\x01");
  EXPECT_NE(msg.find("m.txt: token 6: expected a number (gravity), got '\\x85\\xff\\x01'"), std::string::npos) << msg;
  EXPECT_TRUE(ascii_only(msg)) << msg;
  const std::string kw = model_error("\xc3\xa9seapkm");
  EXPECT_NE(kw.find("expected 'seapkm_model', got '\\xc3\\xa9seapkm'"), std::string::npos) << kw;
}

TEST(TextFormat, LongTokensAreCut) {
  const std::string msg = model_error("seapkm_model 2 gravity 0 0 " + std::string(100000, '7') + "x");
  EXPECT_LT(msg.size(), 160u) << msg;
  EXPECT_NE(msg.find("'777"), std::string::npos) << msg;
  EXPECT_NE(msg.find("...'"), std::string::npos) << msg;
}

TEST(TextFormat, LimbNamesMustBeUtf8) {
  for (const char* bad : {"\xc3(", "\xc0\xaf", "\xed\xa0\x80", "ab\xe2\x82", "\xf8\x88\x80\x80\x80", "\x80"}) {
    const std::string msg = model_error(kHead + bad + " 1 0 1 0\n");
    EXPECT_NE(msg.find("is not UTF-8 text"), std::string::npos) << msg;
    EXPECT_TRUE(ascii_only(msg)) << msg;
  }
  // well-formed names of one to four bytes per character pass; the next error is the next token's
  const std::string ok = model_error(kHead + "Schulter_\xc3\xa4_\xe2\x82\xac_\xf0\x9f\x98\x80 1 0 1 0\n");
  EXPECT_EQ(ok.find("UTF-8"), std::string::npos) << ok;
  EXPECT_NE(ok.find("unexpected end of file, expected joint"), std::string::npos) << ok;
}

TEST(TextFormat, IntegersOutOfRangeAreErrors) {
  for (const char* v : {"1e300", "-1e300", "nan", "inf", "2.5", "4294967297"})
    EXPECT_NE(model_error(std::string("seapkm_model ") + v).find("format version must be an integer"),
              std::string::npos) << v;
}

TEST(TextFormat, DeclaredSampleCountsAllocateNothingBeforeTheData) {
  // a 40-byte file declaring 2e9 samples: the end of the file, not 480 GB of zeros
  const std::string msg = samples_error("seapkm_task_samples 2 2000000000 3 0 ");
  EXPECT_NE(msg.find("s.txt: token 5: unexpected end of file, expected task coordinate"), std::string::npos) << msg;
  EXPECT_NE(samples_error("seapkm_task_samples 2 -1 3").find("negative number of samples"), std::string::npos);
}

TEST(TextFormat, StreamAndFileReadersAgree) {
  std::ostringstream s;
  s.precision(17);
  s << "seapkm_task_samples 2\n2 # two samples\n2\n";
  for (int i = 0; i < 2; ++i) {
    s << 0.5 * i;
    for (int k = 0; k < 10; ++k) s << ' ' << (i + 1) * 0.1 * k - 3e-17;
    s << '\n';
  }
  const std::string path = testing::TempDir() + "seapkm_text_format_samples.txt";
  std::ofstream(path) << s.str();
  const TaskSamples from_file = read_task_samples_text(path);
  std::istringstream in(s.str());
  const TaskSamples from_stream = read_task_samples_text(in, path);
  std::remove(path.c_str());
  ASSERT_EQ(from_file.t.size(), 2u);
  ASSERT_EQ(from_stream.t.size(), 2u);
  EXPECT_EQ(from_file.task_dof, 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(from_file.t[i], from_stream.t[i]);
    EXPECT_TRUE(from_file.x[i].leftCols(5).topRows(2) == from_stream.x[i].leftCols(5).topRows(2));
    // row j, column k = the k-th derivative of coordinate j: the file's (k, j) number
    EXPECT_EQ(from_file.x[i](1, 3), (i + 1) * 0.1 * 7 - 3e-17);
  }
  const std::string missing = testing::TempDir() + "seapkm_no_such_file.txt";
  try {
    read_model_text(missing);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot open");
  }
}
