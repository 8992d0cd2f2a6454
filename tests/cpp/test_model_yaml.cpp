// The YAML model file reader (seapkm/io/model_yaml.hpp): the shipped models, field-path errors,
// and hostile input (size, depth, aliases, bytes, huge numbers), each a clean ModelError. Run under
// AddressSanitizer and UndefinedBehaviorSanitizer by `make test-sanitize`. The comparison with the
// Python loader's messages is tests/python/test_model_yaml_cpp.py.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "seapkm/seapkm.hpp"
#include "seapkm/io/model_yaml.hpp"

using namespace seapkm;

namespace {

const std::string kModels = std::string(SEAPKM_SOURCE_DIR) + "/examples/models/";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The error message of parsing `text`, or "" when it loads.
std::string error_of(const std::string& text) {
  try {
    parse_model_yaml(text);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto k = text.find(from);
  EXPECT_NE(k, std::string::npos) << from;
  if (k != std::string::npos) text.replace(k, from.size(), to);
  return text;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

const std::string& planar() {
  static const std::string text = slurp(kModels + "planar_3rrr.yaml");
  return text;
}

}  // namespace

TEST(ModelYaml, ReadsEveryShippedModel) {
  struct Expect {
    const char* file;
    const char* name;
    int limbs, actuators, task_dof;
  };
  // facts stated in the files themselves (limb lists, actuated joints, platform.task)
  for (const Expect& e : {Expect{"recupera_torso.yaml", "recupera-reha-torso", 6, 6, 6},
                          Expect{"planar_3rrr.yaml", "planar-3rrr", 3, 3, 3},
                          Expect{"planar_4rrr_redundant.yaml", "planar-4rrr-redundant", 4, 4, 3},
                          Expect{"five_bar.yaml", "five-bar", 2, 2, 2},
                          Expect{"delta_3ruu.yaml", "delta-3ruu", 3, 3, 3}}) {
    SCOPED_TRACE(e.file);
    const ModelFile f = read_model_yaml(kModels + e.file);
    EXPECT_EQ(f.name, e.name);
    EXPECT_EQ(f.model.L, e.limbs);
    EXPECT_EQ(f.model.n_actuators, e.actuators);
    EXPECT_EQ(f.model.task_dof, e.task_dof);
    EXPECT_EQ(int(f.task.size()), e.task_dof);
  }
}

TEST(ModelYaml, FileAndTextGiveTheSameModelAndForces) {
  const std::string path = kModels + "recupera_torso.yaml";
  const ModelFile a = read_model_yaml(path);
  const ModelFile b = parse_model_yaml(slurp(path));
  PkmData da(a.model), db(b.model);
  TaskDerivatives x = TaskDerivatives::Zero();
  x.col(0) << 0.01, -0.02, 0.015, 0.05, -0.03, 0.02;
  x.col(1) << 0.1, 0.05, -0.02, 0.2, 0.1, -0.1;
  x.col(2) << 0.5, -0.3, 0.2, 1.0, -0.5, 0.3;
  ASSERT_EQ(solve_task_sample(a.model, da, x), PkmStatus::ok);
  ASSERT_EQ(solve_task_sample(b.model, db, x), PkmStatus::ok);
  for (int i = 0; i < a.model.n_actuators; ++i) {
    EXPECT_EQ(da.u[i], db.u[i]);
    EXPECT_EQ(da.d2u[i], db.d2u[i]);
    EXPECT_EQ(da.tau[i], db.tau[i]);
  }
}

TEST(ModelYaml, ErrorsNameTheFieldPath) {
  EXPECT_EQ(error_of(replaced(planar(), "gravity: [0.0, -9.81, 0.0]", "gravity: [0.0, -9.81]")),
            "gravity: expected 3 numbers, got 2");
  const std::string text = planar();
  // the second joint of the third limb: the 3 + 3 + 2 = 8th "axis:" in the file
  std::size_t k = 0;
  for (int i = 0; i < 8; ++i) k = text.find("axis:", k + 1);
  std::string broken = text;
  broken.replace(text.find('[', k), text.find(']', k) - text.find('[', k) + 1, "[0.0, 1.0]");
  EXPECT_EQ(error_of(broken), "limbs[2].joints[1].axis: expected 3 numbers, got 2");
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: -2\n")),
            "platform.mass: must be non-negative, got -2.0");
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: heavy\n")),
            "platform.mass: expected a number, got 'heavy'");
  EXPECT_EQ(error_of(replaced(planar(), "seapkm: 1\n", "seapkm: 1\ncolour: red\n")),
            "colour: unknown field (allowed: actuators, description, gravity, limbs, name, notes, platform, seapkm)");
  EXPECT_EQ(error_of(replaced(planar(), "  task: [x, y, c]", "  task: [c, x, y]")),
            "platform.task: task coordinates must be distinct and in the order x, y, z, a, b, c, got ['c', 'x', 'y']");
  // PkmModel's own checks come through unchanged
  EXPECT_TRUE(starts_with(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: 2e6\n")), "platform.mass: ")) ;
  // with a path: the file first
  try {
    read_model_yaml(kModels + "no_such_model.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), kModels + "no_such_model.yaml: cannot read model file (No such file or directory)");
  }
  try {
    read_model_yaml(kModels);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), kModels + ": not a regular file");
  }
}

TEST(ModelYaml, RefusesDeepNesting) {
  const std::string deep40 = replaced(planar(), "seapkm: 1\n", "seapkm: 1\nnotes: " + std::string(40, '[') + std::string(40, ']') + "\n");
  EXPECT_NE(error_of(deep40).find("nested deeper than 32 levels"), std::string::npos) << error_of(deep40);
  // 31 brackets inside the top-level mapping: 32 levels with the empty innermost list
  const std::string deep32 = replaced(planar(), "seapkm: 1\n", "seapkm: 1\nnotes: " + std::string(31, '[') + std::string(31, ']') + "\n");
  EXPECT_EQ(error_of(deep32), "notes: expected a string");
  // a million brackets: refused at level 33, in well under a second, without deep recursion
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of("a: " + std::string(1000000, '['));
  EXPECT_NE(e.find("nested deeper than 32 levels"), std::string::npos) << e;
  EXPECT_LT(seconds_since(t0), 30.0);  // only against a hang: sanitizer builds on a loaded machine
  // block nesting
  std::string block;
  for (int i = 0; i < 100; ++i) block += std::string(std::size_t(i), ' ') + "k:\n";
  EXPECT_NE(error_of(block).find("nested deeper than 32 levels"), std::string::npos) << error_of(block);
}

TEST(ModelYaml, BoundsAliasExpansion) {
  // nine levels of ten aliases each: 10^9 values from 1 kB
  std::string bomb = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    bomb += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 10; ++k) bomb += std::string(k ? ", *" : "*") + char(c - 1);
    bomb += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of(bomb);
  EXPECT_NE(e.find("the document expands to more than 1000000 values"), std::string::npos) << e;
  EXPECT_LT(seconds_since(t0), 30.0);  // only against a hang: sanitizer builds on a loaded machine
  // a few aliases are fine (and give the same values)
  const std::string ok = replaced(planar(), "gravity: [0.0, -9.81, 0.0]", "gravity: &g [0.0, -9.81, 0.0]");
  EXPECT_EQ(error_of(ok), "");
  // an alias inside its own anchor, an undefined one
  EXPECT_NE(error_of("a: &x [1, *x]\n").find("a YAML alias refers to a node that contains it"), std::string::npos);
  EXPECT_TRUE(starts_with(error_of("a: *nothing\n"), "malformed YAML at line 1"));
  // a million plain values without aliases: refused as soon as the count passes the limit
  std::string many = "notes: [0";
  for (int i = 0; i < 1000001; ++i) many += ",0";
  EXPECT_NE(error_of(many + "]\n").find("expands to more than 1000000 values"), std::string::npos);
}

TEST(ModelYaml, RefusesBadBytesAndSize) {
  std::string latin1 = planar();
  latin1.replace(latin1.find("planar-3rrr"), 1, "\xe9");
  const std::size_t at = planar().find("planar-3rrr");
  EXPECT_EQ(error_of(latin1), "not UTF-8 text (byte " + std::to_string(at) + ")");
  EXPECT_EQ(error_of(planar() + "\xe2\x82"), "not UTF-8 text (byte " + std::to_string(planar().size()) + ")");
  EXPECT_EQ(error_of("\xed\xa0\x80"), "not UTF-8 text (byte 0)");  // an encoded surrogate
  EXPECT_EQ(error_of("\xc0\x80"), "not UTF-8 text (byte 0)");      // overlong
  EXPECT_EQ(error_of(std::string("name: a\0b\n", 10)),
            "malformed YAML: unacceptable character #x0000: special characters are not allowed");
  EXPECT_EQ(error_of("name: a\x1b[0m\n"),
            "malformed YAML: unacceptable character #x001b: special characters are not allowed");
  // random binary data: always a clean error
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::string bytes(std::size_t(1 + rng() % 4096), '\0');
    for (char& c : bytes) c = char(rng() & 0xFF);
    EXPECT_NE(error_of(bytes), "");
  }
  EXPECT_EQ(error_of(std::string(kModelFileMaxBytes + 1, ' ')), "malformed YAML: the file is larger than 16 MiB");
  EXPECT_EQ(error_of(""), "expected a mapping at the top level");
  EXPECT_EQ(error_of("- 1\n"), "expected a mapping at the top level");
  EXPECT_TRUE(starts_with(error_of(planar() + "---\nseapkm: 1\n"), "malformed YAML at line"));
}

TEST(ModelYaml, HugeNumbersAreRangeCheckedBeforeUse) {
  const std::string big = "1" + std::string(400, '0');
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: " + big + "\n")),
            "platform.mass: a number too large for a double");
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: 1e400\n")), "platform.mass: not finite");
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: -0x" + std::string(300, 'f') + "\n")),
            "platform.mass: a number too large for a double");
  EXPECT_EQ(error_of(replaced(planar(), "[0.0, -9.81, 0.0]", "[0.0, -" + big + ", 0.0]")),
            "gravity: a number too large for a double");
  EXPECT_EQ(error_of(replaced(planar(), "[0.0, -9.81, 0.0]", "[0.0, -1e999, 0.0]")),
            "gravity: non-finite value at index (1,)");
  // 100000 digits, decimal and hexadecimal: no quadratic conversion, a clean error
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: 9" + std::string(100000, '9') + "\n")),
            "platform.mass: a number too large for a double");
  EXPECT_EQ(error_of(replaced(planar(), "  mass: 0.5\n", "  mass: 0x" + std::string(100000, 'f') + "\n")),
            "platform.mass: a number too large for a double");
  EXPECT_LT(seconds_since(t0), 30.0);  // only against a hang: sanitizer builds on a loaded machine
  // YAML 1.1 integers as PyYAML reads them: hexadecimal, octal, sexagesimal, underscores
  for (const auto& [text, value] : {std::pair<const char*, double>{"0x10", 16.0}, {"010", 8.0}, {"1:30", 90.0},
                                    {"1_000", 1000.0}, {"0b101", 5.0}, {"5e-1", 0.5}, {"+.5", 0.5}}) {
    const ModelFile f = parse_model_yaml(replaced(planar(), "  mass: 0.5\n", std::string("  mass: ") + text + "\n"));
    EXPECT_EQ(f.spec.platform.mass, value) << text;
  }
  // 2^64 and beyond: exact integers, rounded once to a double
  const ModelFile f = parse_model_yaml(planar() + "  stroke: 0x10000000000000001\n");
  ASSERT_EQ(f.stroke.size(), 3u);
  EXPECT_EQ(f.stroke[0], 18446744073709551616.0);
  EXPECT_TRUE(f.force_limit.empty());
}

TEST(ModelYaml, RandomCorruptionsFailCleanly) {
  // byte flips, deletions and insertions in a real model: each loads or throws a ModelError
  const std::string base = slurp(kModels + "recupera_torso.yaml");
  std::mt19937 rng(12345);
  int refused = 0;
  const int trials = 300;
  for (int trial = 0; trial < trials; ++trial) {
    std::string text = base;
    const int edits = 1 + int(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text[at] = " :-[]{},&*!|>'\"%@#0123456789.e\n\t\x01\xff"[rng() % 34]; break;
        case 1: text.erase(at, 1 + rng() % 8); break;
        default: text.insert(at, std::string(1 + rng() % 3, "[{&*-:0 \n"[rng() % 9])); break;
      }
    }
    try {
      parse_model_yaml(text);
    } catch (const ModelError& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()), "");
    }
  }
  EXPECT_GT(refused, trials / 2);
}
