// The YAML model file reader (io/model_yaml.hpp). Three stages, each a mirror of the Python
// loader so that both accept the same files and name the same field in their errors:
//   1. text checks: size, UTF-8, YAML's printable characters (python/seapkm/_yaml.py read_text);
//   2. yaml-cpp's event parser builds a small value tree, typing plain scalars as PyYAML's safe
//      loader does with the YAML 1.2 float rule of _yaml.py, with its depth and alias limits;
//   3. the schema checks of python/seapkm/pkm.py, chain.py and _validate.py, in their order and
//      with their messages, then PkmModel's own validation (shared by both languages).
#include "seapkm/io/model_yaml.hpp"

#include <sys/stat.h>

#include <yaml-cpp/anchor.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace seapkm {

namespace {

[[noreturn]] void fail_model(const std::string& where, const std::string& what) { throw ModelError(where + ": " + what); }

// ------------------------------------------------------------------------------------------------
// Values
// ------------------------------------------------------------------------------------------------

struct Value {
  enum Kind : unsigned char { kNull, kBool, kInt, kReal, kStr, kSeq, kMap, kOther };
  Kind kind = kNull;
  bool flag = false;    // kBool: the value; kInt: too large for a double
  bool merge = false;   // the plain scalar "<<" (a merge key)
  double num = 0.0;     // kInt (correctly rounded) or kReal
  std::string text;     // kStr: contents; kInt: decimal digits with sign; kOther: repr
  int line = -1, column = -1;
  std::vector<const Value*> items;                             // kSeq
  std::vector<std::pair<const Value*, const Value*>> entries;  // kMap: unique keys, first-use order
  std::size_t size = 1;                                        // values the node expands to
};

bool is_number(const Value* v) { return v->kind == Value::kInt || v->kind == Value::kReal; }

// A mapping's value for a string key, or nullptr.
const Value* get(const Value* map, const char* key) {
  for (const auto& e : map->entries)
    if (e.first->kind == Value::kStr && e.first->text == key) return e.second;
  return nullptr;
}

// ---- Python's repr() and str() of a value, for messages ----------------------------------------

// Appends code points up to a limit; `over` once more would have followed.
struct ReprOut {
  std::string s;
  std::size_t cps = 0, limit;
  bool over = false;
  explicit ReprOut(std::size_t lim) : limit(lim) {}
  bool full() const { return over; }
  void put_cp(const char* p, std::size_t n) {  // one code point of n bytes
    if (over) return;
    if (cps == limit) {
      over = true;
      return;
    }
    s.append(p, n);
    ++cps;
  }
  void ascii(const std::string& a) {
    for (char c : a) put_cp(&c, 1);
  }
};

std::size_t utf8_len(unsigned char c) { return c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4; }

std::uint32_t utf8_decode(const std::string& s, std::size_t i, std::size_t n) {
  const unsigned char* p = reinterpret_cast<const unsigned char*>(s.data()) + i;
  if (n == 1) return p[0];
  if (n == 2) return ((p[0] & 0x1Fu) << 6) | (p[1] & 0x3Fu);
  if (n == 3) return ((p[0] & 0x0Fu) << 12) | ((p[1] & 0x3Fu) << 6) | (p[2] & 0x3Fu);
  return ((p[0] & 0x07u) << 18) | ((p[1] & 0x3Fu) << 12) | ((p[2] & 0x3Fu) << 6) | (p[3] & 0x3Fu);
}

// Python's str.isprintable for the characters a YAML string can hold (an approximation outside
// Latin-1 and the common separators, which is only a matter of a message's wording).
bool py_printable(std::uint32_t c) {
  if (c < 0x20 || (c >= 0x7F && c <= 0xA0) || c == 0xAD) return false;
  if ((c >= 0x2000 && c <= 0x200F) || (c >= 0x2028 && c <= 0x202F) || (c >= 0x205F && c <= 0x206F)) return false;
  if (c == 0x1680 || c == 0x3000 || c == 0xFEFF || (c >= 0xE000 && c <= 0xF8FF) || (c >= 0xFFF9 && c <= 0xFFFB))
    return false;
  return c != 0xFFFE && c != 0xFFFF;
}

void repr_str(const std::string& s, ReprOut& out) {
  const bool dq = s.find('\'') != std::string::npos && s.find('"') == std::string::npos;
  const char quote = dq ? '"' : '\'';
  out.put_cp(&quote, 1);
  for (std::size_t i = 0; i < s.size() && !out.full();) {
    const std::size_t n = std::min(utf8_len(static_cast<unsigned char>(s[i])), s.size() - i);
    const std::uint32_t c = utf8_decode(s, i, n);
    if (c == '\\' || c == std::uint32_t(quote)) {
      out.ascii(std::string("\\") + char(c));
    } else if (c == '\n') {
      out.ascii("\\n");
    } else if (c == '\r') {
      out.ascii("\\r");
    } else if (c == '\t') {
      out.ascii("\\t");
    } else if (!py_printable(c)) {
      char buf[16];
      if (c < 0x100)
        std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(c));
      else if (c < 0x10000)
        std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
      else
        std::snprintf(buf, sizeof buf, "\\U%08x", unsigned(c));
      out.ascii(buf);
    } else {
      out.put_cp(s.data() + i, n);
    }
    i += n;
  }
  out.put_cp(&quote, 1);
}

// Python's repr(float): the shortest round-trip digits, positional for exponents -4 .. 15.
std::string py_float(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  std::string sci(buf, r.ptr);
  std::string sign;
  if (sci[0] == '-') {
    sign = "-";
    sci.erase(0, 1);
  }
  const std::size_t e = sci.find('e');
  std::string digits = sci.substr(0, e);
  digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
  const int exp10 = std::atoi(sci.c_str() + e + 1);
  const int decpt = exp10 + 1;
  const int nd = int(digits.size());
  std::string out;
  if (decpt <= -4 || decpt > 16) {
    out = digits.substr(0, 1);
    if (nd > 1) out += "." + digits.substr(1);
    char eb[16];
    std::snprintf(eb, sizeof eb, "e%c%02d", exp10 < 0 ? '-' : '+', std::abs(exp10));
    out += eb;
  } else if (decpt <= 0) {
    out = "0." + std::string(std::size_t(-decpt), '0') + digits;
  } else if (decpt >= nd) {
    out = digits + std::string(std::size_t(decpt - nd), '0') + ".0";
  } else {
    out = digits.substr(0, std::size_t(decpt)) + "." + digits.substr(std::size_t(decpt));
  }
  return sign + out;
}

void repr(const Value* v, ReprOut& out) {
  if (out.full()) return;
  switch (v->kind) {
    case Value::kNull: out.ascii("None"); break;
    case Value::kBool: out.ascii(v->flag ? "True" : "False"); break;
    case Value::kInt: out.ascii(v->text); break;
    case Value::kReal: out.ascii(py_float(v->num)); break;
    case Value::kStr: repr_str(v->text, out); break;
    case Value::kOther: out.ascii(v->text); break;
    case Value::kSeq:
      out.ascii("[");
      for (std::size_t i = 0; i < v->items.size() && !out.full(); ++i) {
        if (i) out.ascii(", ");
        repr(v->items[i], out);
      }
      out.ascii("]");
      break;
    case Value::kMap:
      out.ascii("{");
      for (std::size_t i = 0; i < v->entries.size() && !out.full(); ++i) {
        if (i) out.ascii(", ");
        repr(v->entries[i].first, out);
        out.ascii(": ");
        repr(v->entries[i].second, out);
      }
      out.ascii("}");
      break;
  }
}

std::string py_repr(const Value* v) {
  ReprOut out(std::size_t(1) << 20);
  repr(v, out);
  return out.s;
}

// _validate._short: repr cut to 60 characters
std::string py_short(const Value* v) {
  ReprOut out(61);
  repr(v, out);
  if (out.cps <= 60 && !out.over) return out.s;
  // the first 57 code points, then "..."
  std::size_t i = 0;
  for (int k = 0; k < 57 && i < out.s.size(); ++k) i += utf8_len(static_cast<unsigned char>(out.s[i]));
  return out.s.substr(0, std::min(i, out.s.size())) + "...";
}

std::string py_str(const Value* v) { return v->kind == Value::kStr ? v->text : py_repr(v); }

// ------------------------------------------------------------------------------------------------
// Text checks (python/seapkm/_yaml.py read_text; PyYAML's reader)
// ------------------------------------------------------------------------------------------------

// The offset of the first byte that is not part of valid UTF-8 (Python's decoder), or npos.
std::size_t invalid_utf8(const std::string& s) {
  const unsigned char* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + len > n) return i;
    if (p[i + 1] < lo || p[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if (p[i + k] < 0x80 || p[i + k] > 0xBF) return i;
    i += len;
  }
  return std::string::npos;
}

// PyYAML's reader refuses these characters anywhere in a document.
void check_printable(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_len(static_cast<unsigned char>(s[i]));
    const std::uint32_t c = utf8_decode(s, i, n);
    const bool ok = c == 0x09 || c == 0x0A || c == 0x0D || (c >= 0x20 && c <= 0x7E) || c == 0x85 ||
                    (c >= 0xA0 && c <= 0xD7FF) || (c >= 0xE000 && c <= 0xFFFD) || (c >= 0x10000 && c <= 0x10FFFF);
    if (!ok) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "malformed YAML: unacceptable character #x%04x: special characters are not allowed",
                    unsigned(c));
      throw ModelError(buf);
    }
    i += n;
  }
}

// ------------------------------------------------------------------------------------------------
// Scalars typed as PyYAML's safe loader does (YAML 1.1 bool/int/null, the YAML 1.2 float of _yaml.py)
// ------------------------------------------------------------------------------------------------

bool all_of(const std::string& s, std::size_t from, const char* set) {
  if (from >= s.size()) return false;
  for (std::size_t i = from; i < s.size(); ++i)
    if (!std::strchr(set, s[i]) || s[i] == '\0') return false;
  return true;
}

const char* kDigits = "0123456789";
const char* kDigitsU = "0123456789_";

bool match_int(const std::string& v) {
  std::size_t i = (!v.empty() && (v[0] == '-' || v[0] == '+')) ? 1 : 0;
  const std::string r = v.substr(i);
  if (r.empty()) return false;
  if (r.size() > 2 && r.compare(0, 2, "0b") == 0 && all_of(r, 2, "01_")) return true;
  if (r.size() > 1 && r[0] == '0' && all_of(r, 1, "01234567_")) return true;
  if (r == "0") return true;
  if (r.size() > 2 && r.compare(0, 2, "0x") == 0 && all_of(r, 2, "0123456789abcdefABCDEF_")) return true;
  if (r[0] >= '1' && r[0] <= '9') {
    const std::size_t colon = r.find(':');
    const std::string head = r.substr(0, colon);
    if (head.size() > 1 && !all_of(head, 1, kDigitsU)) return false;
    if (colon == std::string::npos) return true;
    // sexagesimal: (:[0-5]?[0-9])+
    std::size_t p = colon;
    while (p < r.size()) {
      if (r[p] != ':') return false;
      std::size_t q = p + 1;
      std::size_t e = r.find(':', q);
      if (e == std::string::npos) e = r.size();
      const std::string part = r.substr(q, e - q);
      if (part.size() == 1) {
        if (!std::isdigit(static_cast<unsigned char>(part[0]))) return false;
      } else if (part.size() == 2) {
        if (part[0] < '0' || part[0] > '5' || !std::isdigit(static_cast<unsigned char>(part[1]))) return false;
      } else {
        return false;
      }
      p = e;
    }
    return true;
  }
  return false;
}

bool match_exponent(const std::string& r, std::size_t i) {  // [eE][-+]?[0-9]+ to the end
  if (i >= r.size() || (r[i] != 'e' && r[i] != 'E')) return false;
  ++i;
  if (i < r.size() && (r[i] == '-' || r[i] == '+')) ++i;
  return all_of(r, i, kDigits);
}

bool match_float(const std::string& v) {
  if (v == ".nan" || v == ".NaN" || v == ".NAN") return true;
  std::size_t i = (!v.empty() && (v[0] == '-' || v[0] == '+')) ? 1 : 0;
  const std::string r = v.substr(i);
  if (r.empty()) return false;
  if (r == ".inf" || r == ".Inf" || r == ".INF") return true;
  auto span = [&](std::size_t from, const char* set) {
    std::size_t k = from;
    while (k < r.size() && std::strchr(set, r[k]) && r[k] != '\0') ++k;
    return k;
  };
  if (r[0] == '.') {  // \.[0-9_]+ exponent?
    const std::size_t k = span(1, kDigitsU);
    if (k == 1) return false;
    return k == r.size() || match_exponent(r, k);
  }
  if (!std::isdigit(static_cast<unsigned char>(r[0]))) return false;
  const std::size_t k = span(1, kDigitsU);
  if (k < r.size() && r[k] == '.') {  // [0-9][0-9_]*\.[0-9_]* exponent?
    const std::size_t m = span(k + 1, kDigitsU);
    return m == r.size() || match_exponent(r, m);
  }
  return match_exponent(r, k);  // [0-9][0-9_]* exponent
}

bool match_timestamp(const std::string& v) {
  auto digits = [&](std::size_t at, std::size_t n) {
    if (at + n > v.size()) return false;
    for (std::size_t k = at; k < at + n; ++k)
      if (!std::isdigit(static_cast<unsigned char>(v[k]))) return false;
    return true;
  };
  if (v.size() == 10 && digits(0, 4) && v[4] == '-' && digits(5, 2) && v[7] == '-' && digits(8, 2)) return true;
  // the long form: YYYY-M[M]-D[D](T|t|spaces)H[H]:MM:SS(.frac)?(zone)?, approximately
  return v.size() > 10 && digits(0, 4) && v[4] == '-' && v.find(':') != std::string::npos &&
         (v.find('T') != std::string::npos || v.find('t') != std::string::npos || v.find(' ') != std::string::npos);
}

// Digits of a non-negative integer in a base, as decimal text (empty when too long to convert).
struct BigDecimal {
  std::vector<std::uint32_t> limbs;  // base 1e9, little-endian
  void mul_add(std::uint32_t base, std::uint32_t digit) {
    std::uint64_t carry = digit;
    for (auto& l : limbs) {
      const std::uint64_t x = std::uint64_t(l) * base + carry;
      l = std::uint32_t(x % 1000000000u);
      carry = x / 1000000000u;
    }
    while (carry) {
      limbs.push_back(std::uint32_t(carry % 1000000000u));
      carry /= 1000000000u;
    }
  }
  std::string str() const {
    if (limbs.empty()) return "0";
    std::string s = std::to_string(limbs.back());
    char buf[16];
    for (std::size_t i = limbs.size() - 1; i-- > 0;) {
      std::snprintf(buf, sizeof buf, "%09u", limbs[i]);
      s += buf;
    }
    return s;
  }
};

constexpr std::size_t kMaxIntLiteral = 20000;  // longer integers are converted approximately (message text only)

// PyYAML's construct_yaml_int: sets kind kInt, its decimal text and its value as a double.
bool construct_int(std::string v, Value& out) {
  v.erase(std::remove(v.begin(), v.end(), '_'), v.end());
  std::string sign;
  if (!v.empty() && (v[0] == '-' || v[0] == '+')) {
    if (v[0] == '-') sign = "-";
    v.erase(0, 1);
  }
  std::string decimal;
  if (v == "0") {
    decimal = "0";
  } else {
    unsigned base = 10;
    std::string digits = v;
    std::vector<std::string> parts;
    if (v.compare(0, 2, "0b") == 0) {
      base = 2, digits = v.substr(2);
    } else if (v.compare(0, 2, "0x") == 0) {
      base = 16, digits = v.substr(2);
    } else if (v[0] == '0') {
      base = 8;
    } else if (v.find(':') != std::string::npos) {
      base = 60;
    }
    if (digits.empty()) return false;  // "0b_": Python's int() refuses it too
    if (base == 10) {
      decimal = digits;
    } else if (digits.size() > kMaxIntLiteral) {
      decimal.clear();
    } else {
      BigDecimal big;
      if (base == 60) {
        std::size_t p = 0;
        while (p <= digits.size()) {
          std::size_t e = digits.find(':', p);
          if (e == std::string::npos) e = digits.size();
          const std::string part = digits.substr(p, e - p);
          // multiply by 60 then add the part (a decimal number; the first may be long)
          big.mul_add(60, 0);
          BigDecimal add;
          for (char c : part) add.mul_add(10, std::uint32_t(c - '0'));
          std::uint64_t carry = 0;
          for (std::size_t k = 0; k < std::max(big.limbs.size(), add.limbs.size()) || carry; ++k) {
            if (k == big.limbs.size()) big.limbs.push_back(0);
            const std::uint64_t x = std::uint64_t(big.limbs[k]) + (k < add.limbs.size() ? add.limbs[k] : 0) + carry;
            big.limbs[k] = std::uint32_t(x % 1000000000u);
            carry = x / 1000000000u;
          }
          p = e + 1;
        }
      } else {
        for (char c : digits) {
          const std::uint32_t d = std::isdigit(static_cast<unsigned char>(c)) ? std::uint32_t(c - '0')
                                  : std::uint32_t(std::tolower(static_cast<unsigned char>(c)) - 'a' + 10);
          big.mul_add(base, d);
        }
      }
      decimal = big.str();
    }
    // no leading zeros
    const std::size_t nz = decimal.find_first_not_of('0');
    if (!decimal.empty()) decimal = nz == std::string::npos ? "0" : decimal.substr(nz);
  }
  out.kind = Value::kInt;
  if (decimal.empty()) {  // too long to convert: certainly beyond a double
    out.text = sign + "<an integer of " + std::to_string(v.size()) + " digits in base " + "2, 8 or 16>";
    out.flag = true;
    out.num = 0.0;
    return true;
  }
  out.text = (decimal == "0") ? "0" : sign + decimal;
  const double x = std::strtod(out.text.c_str(), nullptr);  // correctly rounded, inf on overflow
  out.flag = std::isinf(x);
  out.num = out.flag ? 0.0 : x;
  return true;
}

// PyYAML's construct_yaml_float (after the resolver matched)
bool construct_float(std::string v, Value& out) {
  v.erase(std::remove(v.begin(), v.end(), '_'), v.end());
  for (char& c : v) c = char(std::tolower(static_cast<unsigned char>(c)));
  double sign = 1.0;
  if (!v.empty() && (v[0] == '-' || v[0] == '+')) {
    if (v[0] == '-') sign = -1.0;
    v.erase(0, 1);
  }
  out.kind = Value::kReal;
  if (v == ".inf") {
    out.num = sign * std::numeric_limits<double>::infinity();
    return true;
  }
  if (v == ".nan") {
    out.num = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (v.empty() || v.find_first_of(kDigits) == std::string::npos) return false;  // Python's float() refuses "."
  if (v.find_first_not_of("0123456789.e+-") != std::string::npos) return false;
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end != v.c_str() + v.size()) return false;
  out.num = sign * x;
  return true;
}

// ------------------------------------------------------------------------------------------------
// yaml-cpp events -> values, with the limits of python/seapkm/_yaml.py
// ------------------------------------------------------------------------------------------------

std::string at(int line, int column) {
  return "malformed YAML at line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1) + ": ";
}

// A key as Python's dict sees it: 1, 1.0 and true are one key.
std::string key_identity(const Value* k, std::size_t unique) {
  switch (k->kind) {
    case Value::kNull: return "n";
    case Value::kBool: return k->flag ? "i1" : "i0";
    case Value::kInt: return "i" + k->text;
    case Value::kReal: {
      if (std::isfinite(k->num) && k->num == std::floor(k->num)) {
        char buf[400];
        std::snprintf(buf, sizeof buf, "%.0f", k->num);
        std::string s = buf;
        return s == "-0" ? "i0" : "i" + s;
      }
      if (std::isnan(k->num)) return "nan" + std::to_string(unique);  // never equal
      return "f" + py_float(k->num);
    }
    case Value::kStr: return "s" + k->text;
    default: return "o" + k->text;
  }
}

class Builder : public YAML::EventHandler {
 public:
  explicit Builder(std::deque<Value>& arena) : arena_(arena) {}

  const Value* root() const { return root_; }
  bool got_document() const { return documents_ > 0; }
  const std::string& deferred() const { return deferred_; }

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (documents_++ > 0) throw ModelError(at(mark.line, mark.column) + "but found another document");
  }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    Value* v = make(mark);
    v->kind = Value::kNull;
    finish(v, anchor);
  }

  // PyYAML refuses an anchor name given twice in a document (yaml-cpp would let the second win)
  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    if (!anchor_names_.insert(name).second)
      throw ModelError(at(mark.line, mark.column) + "found duplicate anchor '" + name.substr(0, 80) + "'");
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    if (it == anchors_.end() || it->second == nullptr)  // still open: it contains the alias
      throw ModelError(at(mark.line, mark.column) + "a YAML alias refers to a node that contains it");
    add(it->second, mark);
  }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    Value* v = make(mark);
    if (tag == "?") {
      resolve_plain(value, *v, mark);
    } else if (tag == "!" || tag == "tag:yaml.org,2002:str") {
      v->kind = Value::kStr;
      v->text = value;
    } else if (tag == "tag:yaml.org,2002:null") {
      v->kind = Value::kNull;
    } else if (tag == "tag:yaml.org,2002:bool") {
      std::string l = value;
      for (char& c : l) c = char(std::tolower(static_cast<unsigned char>(c)));
      v->kind = Value::kBool;
      if (l == "yes" || l == "true" || l == "on")
        v->flag = true;
      else if (!(l == "no" || l == "false" || l == "off"))
        defer(mark, "not a boolean: " + value.substr(0, 40));
    } else if (tag == "tag:yaml.org,2002:int") {
      if (!match_int(value) || !construct_int(value, *v)) defer(mark, "not an integer: " + value.substr(0, 40));
    } else if (tag == "tag:yaml.org,2002:float") {
      if (!construct_float(value, *v)) {
        if (match_int(value) && construct_int(value, *v)) {  // Python: float(int(...))
          v->kind = Value::kReal;
          if (v->flag) defer(mark, "a number too large for a double");
        } else {
          defer(mark, "not a float: " + value.substr(0, 40));
        }
      }
    } else if (tag == "tag:yaml.org,2002:timestamp" || tag == "tag:yaml.org,2002:binary") {
      v->kind = Value::kOther;
      v->text = value.substr(0, 40);
    } else {
      defer(mark, "could not determine a constructor for the tag '" + tag.substr(0, 80) + "'");
    }
    finish(v, anchor);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Value* v = make(mark);
    v->kind = Value::kSeq;
    check_collection_tag(tag, "tag:yaml.org,2002:seq", mark);
    open(v, anchor);
  }
  void OnSequenceEnd() override { close(); }

  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    Value* v = make(mark);
    v->kind = Value::kMap;
    check_collection_tag(tag, "tag:yaml.org,2002:map", mark);
    open(v, anchor);
  }
  void OnMapEnd() override {
    Frame& f = stack_.back();
    // PyYAML's flatten_mapping: merged entries first, then the mapping's own; later keys win
    std::vector<std::pair<const Value*, const Value*>> all = std::move(f.merged);
    all.insert(all.end(), f.own.begin(), f.own.end());
    std::unordered_map<std::string, std::size_t> index;
    Value* m = f.node;
    std::size_t unique = 0;
    for (const auto& e : all) {
      const std::string id = key_identity(e.first, unique++);
      const auto it = index.find(id);
      if (it == index.end()) {
        index.emplace(id, m->entries.size());
        m->entries.push_back(e);
      } else {
        m->entries[it->second].second = e.second;
      }
    }
    close();
  }

 private:
  struct Frame {
    Value* node;
    YAML::anchor_t anchor;
    const Value* key = nullptr;  // a mapping's key waiting for its value
    std::vector<std::pair<const Value*, const Value*>> own, merged;
  };

  Value* make(const YAML::Mark& mark) {
    // every value made is at least one value of the expanded document: stop before the memory grows
    if (++made_ > kModelFileMaxValues) throw_expansion(mark);
    // depth: the value's own level (python/seapkm/_yaml.py counts every non-alias node)
    if (int(stack_.size()) + 1 > kModelFileMaxDepth)
      throw ModelError(at(mark.line, mark.column) + "nested deeper than " + std::to_string(kModelFileMaxDepth) +
                       " levels");
    arena_.emplace_back();
    Value* v = &arena_.back();
    v->line = mark.line;
    v->column = mark.column;
    return v;
  }

  [[noreturn]] void throw_expansion(const YAML::Mark& mark) {
    throw ModelError(at(mark.line, mark.column) + "the document expands to more than " +
                     std::to_string(kModelFileMaxValues) + " values (YAML aliases used many times over)");
  }

  void defer(const YAML::Mark& mark, const std::string& what) {
    if (deferred_.empty()) deferred_ = at(mark.line, mark.column) + what;
  }

  void check_collection_tag(const std::string& tag, const char* plain, const YAML::Mark& mark) {
    if (tag != "?" && tag != "!" && tag != plain)
      defer(mark, "could not determine a constructor for the tag '" + tag.substr(0, 80) + "'");
  }

  void resolve_plain(const std::string& s, Value& v, const YAML::Mark& mark) {
    static const std::set<std::string> bools_true = {"yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON"};
    static const std::set<std::string> bools_false = {"no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF"};
    const char first = s.empty() ? '\0' : s[0];
    if (bools_true.count(s) || bools_false.count(s)) {
      v.kind = Value::kBool;
      v.flag = bools_true.count(s) > 0;
      return;
    }
    if (first && std::strchr("-+0123456789", first) && match_int(s)) {
      if (!construct_int(s, v)) defer(mark, "invalid literal for an integer: " + s.substr(0, 40));
      return;
    }
    if (s == "<<") {
      v.kind = Value::kStr;
      v.text = s;
      v.merge = true;
      return;
    }
    if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") {
      v.kind = Value::kNull;
      return;
    }
    if (first >= '0' && first <= '9' && match_timestamp(s)) {
      v.kind = Value::kOther;
      v.text = s.substr(0, 40);
      if (s.size() == 10)  // Python's repr of the date PyYAML makes of it
        v.text = "datetime.date(" + std::to_string(std::atoi(s.c_str())) + ", " + std::to_string(std::atoi(s.c_str() + 5)) +
                 ", " + std::to_string(std::atoi(s.c_str() + 8)) + ")";
      return;
    }
    if (s == "=") {
      defer(mark, "could not determine a constructor for the tag 'tag:yaml.org,2002:value'");
      return;
    }
    if (first && std::strchr("-+0123456789.", first) && match_float(s)) {
      if (!construct_float(s, v)) defer(mark, "could not convert string to float: " + s.substr(0, 40));
      return;
    }
    v.kind = Value::kStr;
    v.text = s;
  }

  void open(Value* v, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) anchors_[anchor] = nullptr;  // defined, not complete
    stack_.push_back(Frame{v, anchor, nullptr, {}, {}});
  }

  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.key) defer(YAML::Mark(), "a mapping key without a value");
    finish(f.node, f.anchor);
  }

  void finish(Value* v, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) anchors_[anchor] = v;
    YAML::Mark mark;
    mark.line = v->line;
    mark.column = v->column;
    add(v, mark);
  }

  void add(const Value* v, const YAML::Mark& mark) {
    if (stack_.empty()) {
      root_ = v;
      return;
    }
    Frame& f = stack_.back();
    Value* parent = f.node;
    parent->size += v->size;
    if (parent->size > kModelFileMaxValues) {
      // python/seapkm/_yaml.py counts after composing; the count cannot shrink, so fail now
      throw_expansion(mark);
    }
    if (parent->kind == Value::kSeq) {
      parent->items.push_back(v);
      return;
    }
    if (!f.key) {
      if (v->kind == Value::kSeq || v->kind == Value::kMap) defer(mark, "found unhashable key");
      f.key = v;
      return;
    }
    const Value* key = f.key;
    f.key = nullptr;
    if (key->merge) {
      auto merge_one = [&](const Value* m) {
        f.merged.insert(f.merged.end(), m->entries.begin(), m->entries.end());
      };
      if (v->kind == Value::kMap) {
        merge_one(v);
      } else if (v->kind == Value::kSeq) {
        // a list of mappings: the first listed wins (PyYAML merges them in reverse order)
        for (const Value* m : v->items)
          if (m->kind != Value::kMap) defer(mark, "expected a mapping for merging");
        for (std::size_t i = v->items.size(); i-- > 0;)
          if (v->items[i]->kind == Value::kMap) merge_one(v->items[i]);
      } else {
        defer(mark, "expected a mapping or list of mappings for merging");
      }
      return;
    }
    if (v->merge) defer(mark, "could not determine a constructor for the tag 'tag:yaml.org,2002:merge'");
    f.own.emplace_back(key, v);
  }

  std::deque<Value>& arena_;
  std::vector<Frame> stack_;
  std::map<YAML::anchor_t, const Value*> anchors_;
  std::set<std::string> anchor_names_;
  const Value* root_ = nullptr;
  int documents_ = 0;
  std::size_t made_ = 0;
  std::string deferred_;
};

// ------------------------------------------------------------------------------------------------
// The schema (python/seapkm/_validate.py, chain.py, pkm.py)
// ------------------------------------------------------------------------------------------------

const char* const kTaskNamesList[6] = {"x", "y", "z", "a", "b", "c"};

// as_vector: a length-n float vector (NaN refused; inf only with allow_inf)
std::vector<double> as_vector(const Value* v, std::size_t n, const std::string& where, bool allow_inf = false) {
  const std::string want = "expected " + std::to_string(n) + " numbers";
  if (v->kind != Value::kSeq) fail_model(where, want);
  if (v->items.size() != n) fail_model(where, want + ", got " + std::to_string(v->items.size()));
  for (const Value* item : v->items)
    if (!is_number(item)) fail_model(where, want + ", got " + py_short(item));
  for (const Value* item : v->items)
    if (item->kind == Value::kInt && item->flag) fail_model(where, "a number too large for a double");
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = v->items[i]->num;
  if (allow_inf) {
    for (double x : a)
      if (std::isnan(x)) fail_model(where, "NaN value");
  } else {
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(a[i])) fail_model(where, "non-finite value at index (" + std::to_string(i) + ",)");
  }
  return a;
}

Vector3 as_vector3(const Value* v, const std::string& where) {
  const std::vector<double> a = as_vector(v, 3, where);
  return Vector3(a[0], a[1], a[2]);
}

// A synthetic one-item list, as body_spec's as_vector([mass], 1, ...)
double as_single(const Value* v, const std::string& where) {
  Value list;
  list.kind = Value::kSeq;
  list.items = {v};
  return as_vector(&list, 1, where)[0];
}

// as_matrix3: `list(value)` of a string gives its characters, of a mapping its keys
Matrix3 as_matrix3(const Value* v, const std::string& where) {
  const std::string want = "expected a 3x3 matrix (3 rows of 3 numbers)";
  std::vector<const Value*> rows;
  std::deque<Value> chars;
  if (v->kind == Value::kSeq) {
    rows = v->items;
  } else if (v->kind == Value::kMap) {
    for (const auto& e : v->entries) rows.push_back(e.first);
  } else if (v->kind == Value::kStr) {
    for (std::size_t i = 0; i < v->text.size() && chars.size() <= 3;) {
      const std::size_t n = utf8_len(static_cast<unsigned char>(v->text[i]));
      chars.emplace_back();
      chars.back().kind = Value::kStr;
      chars.back().text = v->text.substr(i, n);
      i += n;
    }
    std::size_t count = 0;
    for (std::size_t i = 0; i < v->text.size(); i += utf8_len(static_cast<unsigned char>(v->text[i]))) ++count;
    if (count != 3) fail_model(where, want + ", got " + std::to_string(count) + " rows");
    for (const Value& c : chars) rows.push_back(&c);
  } else {
    fail_model(where, want);
  }
  if (rows.size() != 3) fail_model(where, want + ", got " + std::to_string(rows.size()) + " rows");
  Matrix3 M;
  for (int i = 0; i < 3; ++i) M.row(i) = as_vector3(rows[std::size_t(i)], where + "[" + std::to_string(i) + "]");
  return M;
}

double as_number(const Value* v, const std::string& where, bool nonnegative = false) {
  if (!is_number(v)) fail_model(where, "expected a number, got " + py_short(v));
  if (v->kind == Value::kInt && v->flag) fail_model(where, "a number too large for a double");
  const double x = v->num;
  if (!std::isfinite(x)) fail_model(where, "not finite");
  if (nonnegative && !(x >= 0.0)) fail_model(where, "must be non-negative, got " + py_float(x));
  return x;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void check_keys(const Value* d, std::vector<std::string> allowed, const std::string& where) {
  if (d->kind != Value::kMap) fail_model(where.empty() ? "model" : where, "expected a mapping");
  std::sort(allowed.begin(), allowed.end());
  for (const auto& e : d->entries) {
    const bool ok = e.first->kind == Value::kStr &&
                    std::find(allowed.begin(), allowed.end(), e.first->text) != allowed.end();
    if (!ok)
      fail_model(where.empty() ? py_str(e.first) : where + "." + py_str(e.first),
           "unknown field (allowed: " + joined(allowed) + ")");
  }
}

const Value* require(const Value* d, const char* key, const std::string& where) {
  const Value* v = get(d, key);
  if (!v) fail_model(where.empty() ? std::string(key) : where + "." + key, "missing");
  return v;
}

// The first of a mapping's keys outside `allowed`, by Python's sorted() (strings by code point).
const Value* first_unknown(const Value* d, const std::vector<std::string>& allowed) {
  const Value* best = nullptr;
  for (const auto& e : d->entries) {
    const Value* k = e.first;
    if (k->kind == Value::kStr && std::find(allowed.begin(), allowed.end(), k->text) != allowed.end()) continue;
    if (!best || (k->kind == Value::kStr && best->kind == Value::kStr && k->text < best->text)) best = k;
  }
  return best;
}

bool is_str(const Value* v, const char* s) { return v && v->kind == Value::kStr && v->text == s; }

std::vector<std::string> task_names(const Value* v, const std::string& where) {
  if (v->kind != Value::kSeq || v->items.empty())
    fail_model(where, "expected a list of task coordinates, an ordered subset of [x, y, z, a, b, c]");
  std::vector<int> idx;
  std::vector<std::string> names;
  for (const Value* name : v->items) {
    int k = -1;
    if (name->kind == Value::kStr)
      for (int i = 0; i < 6; ++i)
        if (name->text == kTaskNamesList[i]) k = i;
    if (k < 0) fail_model(where, "unknown task coordinate " + py_short(name) + " (allowed: x, y, z, a, b, c)");
    idx.push_back(k);
    names.push_back(name->text);
  }
  for (std::size_t i = 1; i < idx.size(); ++i)
    if (idx[i] <= idx[i - 1])
      fail_model(where, "task coordinates must be distinct and in the order x, y, z, a, b, c, got " + py_repr(v));
  return names;
}

// chain.joint_spec
JointSpec joint_spec(const Value* j, const std::string& where) {
  if (j->kind != Value::kMap) fail_model(where, "expected a mapping with 'type' and 'axis'");
  static const std::vector<std::string> keys = {"type", "axis", "point", "limits", "actuated", "name"};
  if (const Value* k = first_unknown(j, keys)) fail_model(where + "." + py_str(k), "unknown field");
  JointSpec s;
  const Value* kind = get(j, "type");
  if (is_str(kind, "revolute")) {
    s.type = JointType::revolute;
    const Value* point = get(j, "point");
    if (!point) fail_model(where + ".point", "missing (a revolute joint needs a point on its axis)");
    s.point = as_vector3(point, where + ".point");
  } else if (is_str(kind, "prismatic")) {
    s.type = JointType::prismatic;
    if (const Value* point = get(j, "point")) as_vector3(point, where + ".point");
  } else {
    fail_model(where + ".type", "expected 'revolute' or 'prismatic', got " + (kind ? py_repr(kind) : std::string("None")));
  }
  const Value* axis = get(j, "axis");
  if (!axis) fail_model(where + ".axis", "missing");
  s.axis = as_vector3(axis, where + ".axis");
  const Value* limits = get(j, "limits");
  if (limits && limits->kind != Value::kNull) {
    const std::vector<double> lim = as_vector(limits, 2, where + ".limits", true);
    s.lower = lim[0];
    s.upper = lim[1];
  }
  return s;
}

// chain.body_spec
BodySpec body_spec(const Value* b, const std::string& where) {
  if (b->kind != Value::kMap) fail_model(where, "expected a mapping with 'mass'");
  static const std::vector<std::string> keys = {"mass", "com", "inertia", "name"};
  if (const Value* k = first_unknown(b, keys)) fail_model(where + "." + py_str(k), "unknown field");
  const Value* mass = get(b, "mass");
  if (!mass) fail_model(where + ".mass", "missing");
  BodySpec s;
  s.mass = as_single(mass, where + ".mass");
  const Value* com = get(b, "com");
  if (s.mass != 0.0 || com) {
    if (!com) fail_model(where + ".com", "missing");
    s.com = as_vector3(com, where + ".com");
  }
  const Value* inertia = get(b, "inertia");
  if (s.mass != 0.0 || inertia) {
    if (!inertia) fail_model(where + ".inertia", "missing");
    s.inertia = as_matrix3(inertia, where + ".inertia");
  }
  return s;
}

// Building new values for the merged bodies of fixed joints
class Maker {
 public:
  explicit Maker(std::deque<Value>& arena) : arena_(arena) {}
  Value* node(Value::Kind kind) {
    arena_.emplace_back();
    arena_.back().kind = kind;
    return &arena_.back();
  }
  const Value* str(const std::string& s) {
    Value* v = node(Value::kStr);
    v->text = s;
    return v;
  }
  const Value* real(double x) {
    Value* v = node(Value::kReal);
    v->num = x;
    return v;
  }
  const Value* vec3(const double* x) {
    Value* v = node(Value::kSeq);
    for (int i = 0; i < 3; ++i) v->items.push_back(real(x[i]));
    return v;
  }

 private:
  std::deque<Value>& arena_;
};

// pkm._merged_body: one body with the mass properties of two rigidly joined ones
const Value* merged_body(const Value* a, const Value* b, const std::string& where, Maker& make) {
  struct Props {
    double m;
    std::vector<double> c;
    Matrix3 I;
  } props[2];
  const Value* bodies[2] = {a, b};
  const std::string names[2] = {where, where + " (fixed)"};
  for (int k = 0; k < 2; ++k) {
    const Value* body = bodies[k];
    if (body->kind != Value::kMap) fail_model(names[k], "expected a mapping with 'mass'");
    const Value* mass = get(body, "mass");
    props[k].m = mass ? as_number(mass, names[k] + ".mass", true) : 0.0;
    const Value* com = get(body, "com");
    props[k].c = com ? as_vector(com, 3, names[k] + ".com") : std::vector<double>(3, 0.0);
    const Value* inertia = get(body, "inertia");
    props[k].I = inertia ? as_matrix3(inertia, names[k] + ".inertia") : Matrix3::Zero();
  }
  const double m = props[0].m + props[1].m;
  Value* out = make.node(Value::kMap);
  if (m == 0.0) {
    out->entries.emplace_back(make.str("mass"), make.real(0.0));
    return out;
  }
  // numpy's order of operations, element by element
  double com[3];
  for (int i = 0; i < 3; ++i) com[i] = (props[0].m * props[0].c[i] + props[1].m * props[1].c[i]) / m;
  Matrix3 inertia = Matrix3::Zero();
  for (const Props& p : props) {
    double d[3];
    for (int i = 0; i < 3; ++i) d[i] = p.c[i] - com[i];
    const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double shift = (i == j ? dd * 1.0 : dd * 0.0) - d[i] * d[j];
        inertia(i, j) += p.I(i, j) + p.m * shift;
      }
  }
  if (const Value* name = get(a, "name")) out->entries.emplace_back(make.str("name"), name);
  out->entries.emplace_back(make.str("mass"), make.real(m));
  out->entries.emplace_back(make.str("com"), make.vec3(com));
  Value* rows = make.node(Value::kSeq);
  for (int i = 0; i < 3; ++i) {
    const double r[3] = {inertia(i, 0), inertia(i, 1), inertia(i, 2)};
    rows->items.push_back(make.vec3(r));
  }
  out->entries.emplace_back(make.str("inertia"), rows);
  return out;
}

bool is_fixed_joint(const Value* j) { return j->kind == Value::kMap && is_str(get(j, "type"), "fixed"); }

// pkm.merge_fixed_joints: the document with every `type: fixed` joint dropped and its body merged
// into the body before it (a fixed joint first in a limb welds its body to the ground)
const Value* merge_fixed_joints(const Value* doc, Maker& make) {
  const Value* limbs = get(doc, "limbs");
  if (!limbs || limbs->kind != Value::kSeq) return doc;
  bool any = false;
  for (const Value* limb : limbs->items) {
    if (limb->kind != Value::kMap) continue;
    const Value* joints = get(limb, "joints");
    if (joints && joints->kind == Value::kSeq)
      for (const Value* j : joints->items) any = any || is_fixed_joint(j);
  }
  if (!any) return doc;
  Value* new_limbs = make.node(Value::kSeq);
  for (std::size_t l = 0; l < limbs->items.size(); ++l) {
    const Value* limb = limbs->items[l];
    const Value* joints = limb->kind == Value::kMap ? get(limb, "joints") : nullptr;
    const Value* bodies = limb->kind == Value::kMap ? get(limb, "bodies") : nullptr;
    if (!joints || !bodies || joints->kind != Value::kSeq || bodies->kind != Value::kSeq ||
        joints->items.size() != bodies->items.size()) {
      new_limbs->items.push_back(limb);  // the loader names the problem
      continue;
    }
    const std::string lw = "limbs[" + std::to_string(l) + "]";
    std::vector<const Value*> kept_j, kept_b;
    for (std::size_t k = 0; k < joints->items.size(); ++k) {
      const Value* j = joints->items[k];
      const Value* b = bodies->items[k];
      if (!is_fixed_joint(j)) {
        kept_j.push_back(j);
        kept_b.push_back(b);
        continue;
      }
      if (const Value* extra = first_unknown(j, {"type", "name"}))
        fail_model(lw + ".joints[" + std::to_string(k) + "]." + py_str(extra), "a fixed joint takes only 'type' and 'name'");
      if (b->kind != Value::kMap) fail_model(lw + ".bodies[" + std::to_string(k) + "]", "expected a mapping with 'mass'");
      if (!kept_b.empty())
        kept_b.back() = merged_body(kept_b.back(), b, lw + ".bodies[" + std::to_string(long(k) - 1) + "]", make);
    }
    if (kept_j.empty()) fail_model(lw + ".joints", "only fixed joints: a limb needs at least one moving joint");
    Value* nj = make.node(Value::kSeq);
    nj->items = kept_j;
    Value* nb = make.node(Value::kSeq);
    nb->items = kept_b;
    Value* nl = make.node(Value::kMap);
    for (const auto& e : limb->entries) {
      if (is_str(e.first, "joints"))
        nl->entries.emplace_back(e.first, nj);
      else if (is_str(e.first, "bodies"))
        nl->entries.emplace_back(e.first, nb);
      else
        nl->entries.push_back(e);
    }
    new_limbs->items.push_back(nl);
  }
  Value* out = make.node(Value::kMap);
  for (const auto& e : doc->entries) out->entries.emplace_back(e.first, is_str(e.first, "limbs") ? new_limbs : e.second);
  return out;
}

// R = Rx(r) Ry(p) Rz(y) (format order) or Rz(y) Ry(p) Rx(r) (URDF order). Each element of a 3x3
// product is accumulated as the BLAS kernels behind numpy's matmul do on x86-64 CPUs with FMA
// (a0 b0, then two fused multiply-adds), so that the two loaders give the same rotation to the
// last bit there; std::fma rounds once on every machine, so the C++ result itself never varies.
Matrix3 mul3(const Matrix3& A, const Matrix3& B) {
  Matrix3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C(i, j) = std::fma(A(i, 2), B(2, j), std::fma(A(i, 1), B(1, j), A(i, 0) * B(0, j)));
  return C;
}

void axis_rotations(const std::vector<double>& a, Matrix3& Rx, Matrix3& Ry, Matrix3& Rz) {
  const double cx = std::cos(a[0]), sx = std::sin(a[0]), cy = std::cos(a[1]), sy = std::sin(a[1]);
  const double cz = std::cos(a[2]), sz = std::sin(a[2]);
  Rx << 1, 0, 0, 0, cx, -sx, 0, sx, cx;
  Ry << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  Rz << cz, -sz, 0, sz, cz, 0, 0, 0, 1;
}

// pkm.platform_orientation
Matrix3 platform_orientation(const Value* p) {
  static const char* const keys[4] = {"rpy", "rpy_urdf", "quaternion", "matrix"};
  std::vector<std::string> given;
  for (const char* k : keys)
    if (get(p, k)) given.emplace_back(k);
  if (given.size() > 1) {
    std::string s;
    for (const auto& g : given) s += (s.empty() ? "" : " and ") + g;
    fail_model("platform", "give one orientation, not " + s);
  }
  if (given.empty()) return Matrix3::Identity();
  const std::string& key = given[0];
  const std::string where = "platform." + key;
  const Value* v = get(p, key.c_str());
  if (key == "rpy" || key == "rpy_urdf") {
    Matrix3 Rx, Ry, Rz;
    axis_rotations(as_vector(v, 3, where), Rx, Ry, Rz);
    return key == "rpy" ? mul3(mul3(Rx, Ry), Rz) : mul3(mul3(Rz, Ry), Rx);
  }
  if (key == "quaternion") {
    const std::vector<double> q = as_vector(v, 4, where);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(norm > 1e-9)) fail_model(where, "a zero quaternion");
    const double w = q[0] / norm, x = q[1] / norm, y = q[2] / norm, z = q[3] / norm;
    Matrix3 R;
    R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
    return R;
  }
  const Matrix3 R = as_matrix3(v, where);
  if ((R.transpose() * R - Matrix3::Identity()).cwiseAbs().maxCoeff() > 1e-9 || R.determinant() < 0)
    fail_model(where, "not a rotation matrix (R^T R = I and det R = +1, to 1e-9)");
  return R;
}

// pkm.Pkm._build, up to the PkmModel constructor
void build(const Value* d, std::string& name, std::vector<std::string>& task, std::vector<double>& stroke,
           std::vector<double>& force_limit, PkmSpec& spec) {
  check_keys(d, {"seapkm", "name", "gravity", "platform", "limbs", "actuators", "description", "notes"}, "");
  const Value* version = require(d, "seapkm", "");
  const bool v1 = (version->kind == Value::kBool && version->flag) ||
                  (is_number(version) && !(version->kind == Value::kInt && version->flag) && version->num == 1.0);
  if (!v1) fail_model("seapkm", "unsupported format version " + py_repr(version) + " (this library reads version 1)");
  for (const char* key : {"name", "description", "notes"}) {
    const Value* v = get(d, key);
    if (v && v->kind != Value::kStr) fail_model(key, "expected a string");
  }
  const Value* name_v = get(d, "name");
  name = name_v ? name_v->text : "pkm";
  if (const Value* g = get(d, "gravity"))
    spec.gravity = as_vector3(g, "gravity");
  else
    spec.gravity = Vector3(0.0, 0.0, -9.81);

  const Value* p = require(d, "platform", "");
  check_keys(p, {"position", "rpy", "rpy_urdf", "quaternion", "matrix", "mass", "com", "inertia", "task"}, "platform");
  const Vector3 position = as_vector3(require(p, "position", "platform"), "platform.position");
  const Matrix3 R = platform_orientation(p);
  spec.platform.home = Pose(R, position);
  spec.platform.mass = as_number(require(p, "mass", "platform"), "platform.mass", true);
  if (const Value* com = get(p, "com")) spec.platform.com = as_vector3(com, "platform.com");
  if (const Value* inertia = get(p, "inertia")) spec.platform.inertia = as_matrix3(inertia, "platform.inertia");
  const Value* task_v = get(p, "task");
  task = task_v ? task_names(task_v, "platform.task") : std::vector<std::string>(kTaskNamesList, kTaskNamesList + 6);
  spec.platform.task.clear();
  for (const auto& n : task)
    for (int i = 0; i < 6; ++i)
      if (n == kTaskNamesList[i]) spec.platform.task.push_back(i);

  const Value* limbs = require(d, "limbs", "");
  if (limbs->kind != Value::kSeq || limbs->items.empty()) fail_model("limbs", "expected a list of limbs");
  std::vector<std::string> limb_names;
  for (std::size_t l = 0; l < limbs->items.size(); ++l) {
    const Value* limb = limbs->items[l];
    const std::string where = "limbs[" + std::to_string(l) + "]";
    check_keys(limb, {"name", "joints", "bodies", "attach"}, where);
    const Value* joints = require(limb, "joints", where);
    const Value* bodies = require(limb, "bodies", where);
    if (joints->kind != Value::kSeq) fail_model(where + ".joints", "expected a list");
    if (bodies->kind != Value::kSeq) fail_model(where + ".bodies", "expected a list");
    if (bodies->items.size() != joints->items.size())
      fail_model(where + ".bodies", "expected one body per joint (" + std::to_string(joints->items.size()) + "), got " +
                                  std::to_string(bodies->items.size()));
    LimbSpec s;
    const Value* lname = get(limb, "name");
    if (lname && lname->kind != Value::kStr) fail_model(where + ".name", "expected a string");
    s.name = lname ? lname->text : "limb" + std::to_string(l + 1);
    for (std::size_t k = 0; k < joints->items.size(); ++k)
      s.joints.push_back(joint_spec(joints->items[k], where + ".joints[" + std::to_string(k) + "]"));
    for (std::size_t k = 0; k < bodies->items.size(); ++k)
      s.bodies.push_back(body_spec(bodies->items[k], where + ".bodies[" + std::to_string(k) + "]"));
    for (std::size_t k = 0; k < joints->items.size(); ++k) {
      const Value* act = get(joints->items[k], "actuated");
      if (act && act->kind != Value::kBool)
        fail_model(where + ".joints[" + std::to_string(k) + "].actuated", "expected true or false");
      if (act && act->flag) s.actuated_joints.push_back(int(k));
    }
    if (const Value* attach = get(limb, "attach")) s.attach = as_vector3(attach, where + ".attach");
    limb_names.push_back(s.name);
    spec.limbs.push_back(std::move(s));
  }
  {
    std::set<std::string> unique(limb_names.begin(), limb_names.end());
    if (unique.size() != limb_names.size()) fail_model("limbs", "limb names must be unique");
  }

  const Value* a = require(d, "actuators", "");
  check_keys(a, {"stiffness", "motor_inertia", "motor_damping", "redundancy", "weights", "stroke", "force_limit"},
             "actuators");
  std::size_t n_act = 0;
  std::string odd;
  for (std::size_t l = 0; l < spec.limbs.size(); ++l) {
    const std::size_t c = spec.limbs[l].actuated_joints.size();
    n_act += c;
    if (c != 1)
      odd += (odd.empty() ? "" : "; ") + std::string("limbs[") + std::to_string(l) + "] (" + limb_names[l] + ") has " +
             std::to_string(c);
  }
  if (n_act == 0) fail_model("limbs", "no joint has 'actuated: true'");
  for (const char* key : {"stiffness", "motor_inertia", "motor_damping", "weights", "stroke", "force_limit"}) {
    const Value* v = get(a, key);
    if (v && v->kind == Value::kSeq && v->items.size() != n_act)
      fail_model(std::string("actuators.") + key,
           "expected " + std::to_string(n_act) + " numbers, one per actuated joint in limb order then joint order" +
               (odd.empty() ? "" : " (" + odd + " actuated joints)") + ", got " + std::to_string(v->items.size()));
  }
  const std::vector<double> K = as_vector(require(a, "stiffness", "actuators"), n_act, "actuators.stiffness");
  const std::vector<double> Mm = as_vector(require(a, "motor_inertia", "actuators"), n_act, "actuators.motor_inertia");
  const Value* dm = get(a, "motor_damping");
  const std::vector<double> Dm = dm ? as_vector(dm, n_act, "actuators.motor_damping") : std::vector<double>(n_act, 0.0);
  for (std::size_t i = 0; i < n_act; ++i) {
    ActuatorSpec act;
    act.stiffness = K[i];
    act.motor_inertia = Mm[i];
    act.motor_damping = Dm[i];
    spec.actuators.push_back(act);
  }
  if (const Value* r = get(a, "redundancy")) {
    if (!is_str(r, "minimum-norm")) fail_model("actuators.redundancy", "expected 'minimum-norm', got " + py_repr(r));
    spec.redundancy.minimum_norm = true;
  }
  if (const Value* w = get(a, "weights")) spec.redundancy.weights = as_vector(w, n_act, "actuators.weights");
  for (const char* key : {"stroke", "force_limit"}) {
    const Value* v = get(a, key);
    if (!v) continue;
    const std::string where = std::string("actuators.") + key;
    std::vector<double> lim;
    if (is_number(v)) {  // one number for all
      Value list;
      list.kind = Value::kSeq;
      list.items.assign(n_act, v);
      lim = as_vector(&list, n_act, where, true);
    } else {
      lim = as_vector(v, n_act, where, true);
    }
    for (double x : lim)
      if (x <= 0) fail_model(where, "expected positive limits (.inf for none)");
    (std::string(key) == "stroke" ? stroke : force_limit) = lim;
  }
}

ModelFile parse(const std::string& text) {
  if (text.size() > kModelFileMaxBytes)
    throw ModelError("malformed YAML: the file is larger than " + std::to_string(kModelFileMaxBytes >> 20) + " MiB");
  const std::size_t bad = invalid_utf8(text);
  if (bad != std::string::npos) throw ModelError("not UTF-8 text (byte " + std::to_string(bad) + ")");
  check_printable(text);

  std::deque<Value> arena;
  Builder builder(arena);
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(builder)) {
    }
  } catch (const YAML::Exception& e) {
    throw ModelError(at(e.mark.line, e.mark.column) + e.msg);
  }
  if (!builder.deferred().empty()) throw ModelError(builder.deferred());
  const Value* doc = builder.root();
  if (!doc || doc->kind != Value::kMap) throw ModelError("expected a mapping at the top level");

  Maker make(arena);
  std::string name;
  std::vector<std::string> task;
  std::vector<double> stroke, force_limit;
  PkmSpec spec;
  doc = merge_fixed_joints(doc, make);
  build(doc, name, task, stroke, force_limit, spec);
  try {
    PkmModel model = spec.build();
    return ModelFile{std::move(name), std::move(task), std::move(stroke), std::move(force_limit), spec,
                     std::move(model)};
  } catch (const std::invalid_argument& e) {
    throw ModelError(e.what());
  }
}

}  // namespace

ModelFile parse_model_yaml(const std::string& text, const std::string& source) {
  try {
    return parse(text);
  } catch (const ModelError& e) {
    if (source.empty()) throw;
    throw ModelError(source + ": " + e.what());
  }
}

ModelFile read_model_yaml(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    throw ModelError(path + ": cannot read model file (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw ModelError(path + ": not a regular file");
  if (std::uint64_t(st.st_size) > kModelFileMaxBytes)
    throw ModelError(path + ": larger than " + std::to_string(kModelFileMaxBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot read model file (" + std::strerror(errno) + ")");
  std::string text;
  text.resize(std::size_t(st.st_size) + 1);  // one more: a file that grew since stat is seen
  in.read(&text[0], std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  if (text.size() > kModelFileMaxBytes)
    throw ModelError(path + ": larger than " + std::to_string(kModelFileMaxBytes >> 20) + " MiB");
  return parse_model_yaml(text, path);
}

}  // namespace seapkm
