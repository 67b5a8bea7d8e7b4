// The direct reader of the JSON packing form: one pass over the text into the Packing, declining
// (for the strict parse-tree reader to explain) whatever it does not recognise.
// SPDX-License-Identifier: MIT
#include "core/io/packing_json.hpp"

#include <Eigen/LU>  // Cell::Cell computes det(h)
#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>

#include "core/error.hpp"

namespace dem {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Recursive descent over the fixed shape of the document. Every method returns false where the
// text departs from what it takes; nothing is reported, the strict reader does that.
class DirectReader {
 public:
  explicit DirectReader(std::string_view text)
      : text_(text), at_(text.data()), end_(text.data() + text.size()) {}

  std::optional<Packing> read() {
    Packing packing;
    // Every '[' opens at most one centre, so their count bounds the spheres: the arrays grow
    // once, without the copies (and fresh pages) of repeated doubling.
    const std::size_t most = static_cast<std::size_t>(std::count(text_.begin(), text_.end(), '['));
    packing.x.reserve(most);
    packing.radius.reserve(most);
    Eigen::Matrix3d h;
    const bool is_read =
        object<6>({"format", "version", "units", "spec", "cell", "spheres"}, [&](std::size_t key) {
          switch (key) {
            case 0:
              return is_string("dempc-packing");
            case 1: {
              std::uint64_t version = 0;
              return unsigned_integer(version) && version == 1;
            }
            case 2:
              return is_string("SI");
            case 3:
              return spec(packing.spec);
            case 4:
              return cell(h);
            default:
              return spheres(packing);
          }
        });
    skip_space();
    if (!is_read || at_ != end_ || packing.x.size() != packing.radius.size()) return std::nullopt;
    for (const double r : packing.radius) {
      if (!(r > 0.0)) return std::nullopt;
    }
    try {
      packing.cell = Cell(h);
    } catch (const InputError&) {
      return std::nullopt;
    }
    return packing;
  }

 private:
  void skip_space() {
    while (at_ < end_ && (*at_ == ' ' || *at_ == '\n' || *at_ == '\r' || *at_ == '\t')) ++at_;
  }
  bool consume(char c) {
    skip_space();
    if (at_ < end_ && *at_ == c) {
      ++at_;
      return true;
    }
    return false;
  }

  // A string of printable ASCII without escapes.
  bool string(std::string_view& value) {
    if (!consume('"')) return false;
    const char* from = at_;
    while (at_ < end_ && *at_ != '"') {
      const auto c = static_cast<unsigned char>(*at_);
      if (c < 0x20 || c >= 0x7f || c == '\\') return false;
      ++at_;
    }
    if (at_ == end_) return false;
    value = std::string_view(from, static_cast<std::size_t>(at_ - from));
    ++at_;
    return true;
  }
  bool is_string(std::string_view expected) {
    std::string_view value;
    return string(value) && value == expected;
  }

  // A JSON number, converted as the parse-tree reader converts it: correctly rounded, and an
  // integer literal as an integer first (so "-0" is +0.0).
  bool number(double& value) {
    skip_space();
    const char* from = at_;
    const char* p = at_;
    if (p < end_ && *p == '-') ++p;
    if (p < end_ && *p == '0') {
      ++p;
    } else if (p < end_ && *p >= '1' && *p <= '9') {
      while (p < end_ && is_digit(*p)) ++p;
    } else {
      return false;
    }
    bool is_integer = true;
    if (p < end_ && *p == '.') {
      is_integer = false;
      if (++p == end_ || !is_digit(*p)) return false;
      while (p < end_ && is_digit(*p)) ++p;
    }
    if (p < end_ && (*p == 'e' || *p == 'E')) {
      is_integer = false;
      if (++p < end_ && (*p == '+' || *p == '-')) ++p;
      if (p == end_ || !is_digit(*p)) return false;
      while (p < end_ && is_digit(*p)) ++p;
    }
    const auto result = std::from_chars(from, p, value);
    if (result.ec != std::errc() || result.ptr != p) return false;  // overflow, underflow
    if (is_integer && value == 0.0) value = 0.0;
    at_ = p;
    return true;
  }

  // A non-negative integer literal that fits 64 bits.
  bool unsigned_integer(std::uint64_t& value) {
    skip_space();
    const char* p = at_;
    if (p == end_ || !is_digit(*p) || (*p == '0' && p + 1 < end_ && is_digit(p[1]))) return false;
    const auto result = std::from_chars(p, end_, value);
    if (result.ec != std::errc()) return false;
    at_ = result.ptr;
    return at_ == end_ || (*at_ != '.' && *at_ != 'e' && *at_ != 'E');
  }

  // An object whose keys are exactly `keys`, in any order, each once; value(k) reads keys[k]'s.
  template <std::size_t K, class Value>
  bool object(const std::array<std::string_view, K>& keys, Value&& value) {
    if (!consume('{')) return false;
    unsigned seen = 0;
    if (consume('}')) return false;
    do {
      std::string_view key;
      if (!string(key)) return false;
      const std::size_t k =
          static_cast<std::size_t>(std::find(keys.begin(), keys.end(), key) - keys.begin());
      if (k == K || (seen >> k & 1u) != 0 || !consume(':') || !value(k)) return false;
      seen |= 1u << k;
    } while (consume(','));
    return consume('}') && seen == (1u << K) - 1;
  }

  // An array; item() reads one element.
  template <class Item>
  bool array(Item&& item) {
    if (!consume('[')) return false;
    if (consume(']')) return true;
    do {
      if (!item()) return false;
    } while (consume(','));
    return consume(']');
  }

  bool triple(Eigen::Vector3d& v) {
    return consume('[') && number(v[0]) && consume(',') && number(v[1]) && consume(',') &&
           number(v[2]) && consume(']');
  }

  bool spec(PackingSpec& spec) {
    return object<5>({"particles", "mean_radius", "radius_ratio", "packing_fraction", "seed"},
                     [&](std::size_t key) {
                       switch (key) {
                         case 0:
                           return unsigned_integer(spec.particles);
                         case 1:
                           return number(spec.mean_radius);
                         case 2:
                           return number(spec.radius_ratio);
                         case 3:
                           return number(spec.packing_fraction);
                         default:
                           return unsigned_integer(spec.seed);
                       }
                     });
  }

  bool cell(Eigen::Matrix3d& h) {
    return object<1>({"edges"}, [&](std::size_t) {
      int d = 0;
      return array([&] {
               Eigen::Vector3d edge;
               if (d == 3 || !triple(edge)) return false;
               h.col(d++) = edge;
               return true;
             }) &&
             d == 3;
    });
  }

  bool spheres(Packing& packing) {
    return object<2>({"x", "radius"}, [&](std::size_t key) {
      if (key == 0) {
        return array([&] {
          Eigen::Vector3d x;
          if (!triple(x)) return false;
          packing.x.push_back(x);
          return true;
        });
      }
      return array([&] {
        double r;
        if (!number(r)) return false;
        packing.radius.push_back(r);
        return true;
      });
    });
  }

  std::string_view text_;
  const char* at_;
  const char* end_;
};

}  // namespace

std::optional<Packing> read_packing_json_direct(std::string_view text) {
  return DirectReader(text).read();
}

}  // namespace dem
