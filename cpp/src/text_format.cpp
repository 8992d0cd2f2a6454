#include "seapkm/io/text_format.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace seapkm {

namespace {

// A token as an error message may show it: printable ASCII, other bytes as \xNN, at most 40
// characters (a message never carries a file's raw bytes, which need not be text).
std::string quoted(const std::string& token) {
  static const char hex[] = "0123456789abcdef";
  std::string q = "'";
  for (size_t i = 0; i < token.size(); ++i) {
    if (q.size() > 40) {
      q += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      q += static_cast<char>(c);
    } else {
      q += "\\x";
      q += hex[c >> 4];
      q += hex[c & 15];
    }
  }
  return q + "'";
}

// Well-formed UTF-8 (a name ends up in the messages of the model and of Python's errors).
bool is_utf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int more = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (more < 0 || s.size() - i <= size_t(more)) return false;  // truncated sequence
    unsigned long cp = more ? (c & (0x3f >> more)) : c;
    for (int k = 1; k <= more; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d >> 6) != 2) return false;
      cp = (cp << 6) | (d & 0x3f);
    }
    static const unsigned long least[] = {0, 0x80, 0x800, 0x10000};
    if (cp < least[more] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;  // overlong, surrogate
    i += more + 1;
  }
  return true;
}

// Token reader with '#' comments and error messages that name the file and the token number.
class Tokens {
 public:
  Tokens(std::istream& in, const std::string& name) : path_(name), in_(in) {}

  std::string word(const char* what) {
    std::string s;
    while (in_ >> s) {
      if (s[0] != '#') {
        ++count_;
        return s;
      }
      std::string rest;
      std::getline(in_, rest);
    }
    fail(std::string("unexpected end of file, expected ") + what);
  }

  void expect(const char* keyword) {
    const std::string s = word(keyword);
    if (s != keyword) fail(std::string("expected '") + keyword + "', got " + quoted(s));
  }

  double number(const char* what) {
    const std::string s = word(what);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') fail(std::string("expected a number (") + what + "), got " + quoted(s));
    return v;
  }

  int integer(const char* what) {
    const double v = number(what);
    // range first: casting a double outside int's range (or NaN) is undefined behaviour
    if (!(v >= -2147483647.0 && v <= 2147483647.0) || v != static_cast<int>(v))
      fail(std::string(what) + " must be an integer");
    return static_cast<int>(v);
  }

  Vector3 vec3(const char* what) {
    Vector3 v;
    for (int i = 0; i < 3; ++i) v[i] = number(what);
    return v;
  }

  Matrix3 mat3(const char* what) {
    Matrix3 M;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) M(i, j) = number(what);
    return M;
  }

  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream s;
    s << path_ << ": token " << count_ << ": " << what;
    throw std::runtime_error(s.str());
  }

 private:
  std::string path_;
  std::istream& in_;
  long count_ = 0;
};

std::ifstream open_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open");
  return f;
}

}  // namespace

PkmSpec read_model_text(const std::string& path) {
  std::ifstream f = open_text(path);
  return read_model_text(f, path);
}

TaskSamples read_task_samples_text(const std::string& path) {
  std::ifstream f = open_text(path);
  return read_task_samples_text(f, path);
}

PkmSpec read_model_text(std::istream& stream, const std::string& name) {
  Tokens in(stream, name);
  PkmSpec spec;
  in.expect("seapkm_model");
  const int version = in.integer("format version");
  if (version != 1 && version != 2) in.fail("unsupported format version (this library reads 1 and 2)");
  in.expect("gravity");
  spec.gravity = in.vec3("gravity");
  in.expect("platform_home");
  const Matrix3 R = in.mat3("platform_home rotation");
  const Vector3 r = in.vec3("platform_home position");
  spec.platform.home = Pose(R, r);
  in.expect("platform_body");
  spec.platform.mass = in.number("platform mass");
  spec.platform.com = in.vec3("platform com");
  spec.platform.inertia = in.mat3("platform inertia");
  if (version >= 2) {
    in.expect("task");
    const int D = in.integer("number of task coordinates");
    if (D < 1 || D > 6) in.fail("number of task coordinates must be 1..6");
    spec.platform.task.resize(D);
    for (int& k : spec.platform.task) k = in.integer("task coordinate index");
  }
  in.expect("limbs");
  const int L = in.integer("number of limbs");
  if (L < 1 || L > 64) in.fail("implausible number of limbs");
  spec.limbs.resize(L);
  for (LimbSpec& limb : spec.limbs) {
    in.expect("limb");
    limb.name = in.word("limb name");
    if (!is_utf8(limb.name)) in.fail("limb name " + quoted(limb.name) + " is not UTF-8 text");
    if (version == 1) {
      limb.actuated = in.integer("actuated joint index");
    } else {
      const int n_act = in.integer("number of actuated joints");
      if (n_act < 0 || n_act > 6) in.fail("number of actuated joints must be 0..6");
      limb.actuated_joints.resize(n_act);
      for (int& k : limb.actuated_joints) k = in.integer("actuated joint index");
    }
    const int n = in.integer("number of joints");
    if (n < 1 || n > 64) in.fail("implausible number of joints");
    if (in.integer("attach flag") != 0) limb.attach = in.vec3("attach point");
    limb.joints.resize(n);
    for (JointSpec& j : limb.joints) {
      in.expect("joint");
      const std::string type = in.word("joint type");
      if (type == "revolute")
        j.type = JointType::revolute;
      else if (type == "prismatic")
        j.type = JointType::prismatic;
      else
        in.fail("joint type must be revolute or prismatic, got " + quoted(type));
      j.axis = in.vec3("joint axis");
      j.point = in.vec3("joint point");
      j.lower = in.number("joint lower limit");
      j.upper = in.number("joint upper limit");
    }
    limb.bodies.resize(n);
    for (BodySpec& b : limb.bodies) {
      in.expect("body");
      b.mass = in.number("body mass");
      b.com = in.vec3("body com");
      b.inertia = in.mat3("body inertia");
    }
  }
  int n_actuators = L;
  if (version >= 2) {
    in.expect("actuators");
    n_actuators = in.integer("number of actuators");
    if (n_actuators < 0 || n_actuators > kMaxActuators) in.fail("implausible number of actuators");
  }
  spec.actuators.resize(n_actuators);
  for (ActuatorSpec& a : spec.actuators) {
    in.expect("actuator");
    a.stiffness = in.number("stiffness");
    a.motor_inertia = in.number("motor inertia");
    a.motor_damping = in.number("motor damping");
  }
  if (version >= 2) {
    in.expect("redundancy");
    const std::string rule = in.word("redundancy rule");
    if (rule == "minimum-norm") {
      spec.redundancy.minimum_norm = true;
      const int n_w = in.integer("number of weights");
      if (n_w < 0 || n_w > kMaxActuators) in.fail("implausible number of weights");
      spec.redundancy.weights.resize(n_w);
      for (double& w : spec.redundancy.weights) w = in.number("weight");
    } else if (rule != "none") {
      in.fail("redundancy must be none or minimum-norm, got " + quoted(rule));
    }
  }
  return spec;
}

TaskSamples read_task_samples_text(std::istream& stream, const std::string& name) {
  Tokens in(stream, name);
  in.expect("seapkm_task_samples");
  const int version = in.integer("format version");
  if (version != 1 && version != 2) in.fail("unsupported format version (this library reads 1 and 2)");
  const int N = in.integer("number of samples");
  if (N < 0) in.fail("negative number of samples");
  const int D = version == 1 ? 6 : in.integer("number of task coordinates");
  if (D < 1 || D > 6) in.fail("number of task coordinates must be 1..6");
  TaskSamples s;
  s.task_dof = D;
  // grow as rows are read: a header promising more samples than the file holds allocates nothing
  for (int i = 0; i < N; ++i) {
    s.t.push_back(in.number("time"));
    TaskDerivatives x = TaskDerivatives::Zero();
    for (int k = 0; k < 5; ++k)
      for (int j = 0; j < D; ++j) x(j, k) = in.number("task coordinate");
    s.x.push_back(x);
  }
  return s;
}

}  // namespace seapkm
