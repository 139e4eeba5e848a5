#include "itasc/meta/spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "itasc/core/suggest.hpp"

namespace itasc::meta {
namespace {

using dsl::Value;
using dsl::ValueKind;

// "a Task", "an Object".
std::string a(std::string_view word) {
  const bool vowel =
      !word.empty() && std::string_view("AEIOUaeiou").find(word[0]) != std::string_view::npos;
  return std::string(vowel ? "an " : "a ") + std::string(word);
}

std::string bound(double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.14g", b);
  return buf;
}

class StringSpec final : public Spec {
 public:
  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (v.is_string()) return true;
    d.error(path, "not a string but a " + std::string(v.type_name()), v.where);
    return false;
  }
  bool accepts(const Value& v) const override { return v.is_string(); }
  std::string expected() const override { return "a string"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::String;
    return i;
  }
};

class NumberSpec final : public Spec {
 public:
  explicit NumberSpec(NumberOptions o) : o_(o) {}
  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (!v.is_number()) {
      d.error(path, "not a number but a " + std::string(v.type_name()), v.where);
      return false;
    }
    const std::string value = dsl::format_number(v.number, v.integer);
    // Every number of a model (weights, priorities, placements) is finite; an infinity would
    // pass the range checks below and fail only when the controller runs.
    if (std::isinf(v.number)) {
      d.error(path, "number value=" + value + " is not finite", v.where);
      return false;
    }
    if (o_.min && v.number < *o_.min) {
      d.error(path, "number value=" + value + " beneath min=" + bound(*o_.min), v.where);
      return false;
    }
    if (o_.max && v.number > *o_.max) {
      d.error(path, "number value=" + value + " above max=" + bound(*o_.max), v.where);
      return false;
    }
    if (v.number != v.number) {
      d.error(path, "number value=" + value + " is not a number", v.where);
      return false;
    }
    return true;
  }
  bool accepts(const Value& v) const override { return v.is_number(); }
  std::string expected() const override { return "a number"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::Number;
    i.number = &o_;
    return i;
  }

 private:
  NumberOptions o_;
};

class BoolSpec final : public Spec {
 public:
  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (v.kind == ValueKind::Boolean) return true;
    d.error(path, "not a boolean but a " + std::string(v.type_name()), v.where);
    return false;
  }
  bool accepts(const Value& v) const override { return v.kind == ValueKind::Boolean; }
  std::string expected() const override { return "a boolean"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::Bool;
    return i;
  }
};

class EnumSpec final : public Spec {
 public:
  explicit EnumSpec(std::vector<std::string> values) : values_(std::move(values)) {}
  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (!v.is_string()) {
      d.error(path, "not a string but a " + std::string(v.type_name()), v.where);
      return false;
    }
    if (std::find(values_.begin(), values_.end(), v.string) != values_.end()) return true;
    std::string valid;
    for (const std::string& s : values_) valid += (valid.empty() ? "" : ", ") + s;
    d.error(path, "invalid enum value: " + v.string + " (valid: " + valid + ")", v.where,
            did_you_mean(v.string, values_));
    return false;
  }
  bool accepts(const Value& v) const override { return v.is_string(); }
  std::string expected() const override { return "one of the enum values"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::Enum;
    i.values = &values_;
    return i;
  }

 private:
  std::vector<std::string> values_;
};

class AnySpec final : public Spec {
 public:
  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (!v.is_nil()) return true;
    d.error(path, "not a value but a nil", v.where);
    return false;
  }
  bool accepts(const Value& v) const override { return !v.is_nil(); }
  std::string expected() const override { return "a value"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::Any;
    return i;
  }
};

class TableSpec : public Spec {
 public:
  explicit TableSpec(TableOptions o) : o_(std::move(o)) {
    for (const auto& [k, s] : o_.dict) keys_.push_back(k);
  }

  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (!v.is_table()) {
      d.error(path, "not a table but a " + std::string(v.type_name()), v.where);
      return false;
    }
    return check_table(v, path, d);
  }
  bool accepts(const Value& v) const override { return v.is_table() && v.cls.empty(); }
  std::string expected() const override { return "a table {...}"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::Table;
    i.table = &o_;
    return i;
  }

 protected:
  bool check_table(const Value& v, const std::string& path, Diagnostics& d) const {
    const std::size_t before = d.count(Severity::Error);
    const bool dict_sealed = o_.sealed == Sealed::Dict || o_.sealed == Sealed::Both;
    const bool array_sealed = o_.sealed == Sealed::Array || o_.sealed == Sealed::Both;
    for (const dsl::Field& f : v.fields) {
      const SpecPtr* spec = nullptr;
      for (const auto& [k, s] : o_.dict) {
        if (k == f.key) spec = &s;
      }
      const std::string fpath = join(path, f.key);
      if (spec != nullptr) {
        (*spec)->check(f.value, fpath, d);
      } else if (dict_sealed) {
        std::vector<std::string> absent;
        for (const std::string& k : keys_) {
          if (v.field(k) == nullptr) absent.push_back(k);
        }
        std::string help = did_you_mean(f.key, absent);
        if (help.empty()) help = did_you_mean(f.key, keys_);
        d.error(fpath,
                "illegal field '" + f.key + "' in sealed dict (value: " + f.value.describe() + ")",
                f.where, help);
      }
    }
    for (const auto& [k, s] : o_.dict) {
      if (v.field(k) != nullptr) continue;
      if (std::find(o_.optional.begin(), o_.optional.end(), k) != o_.optional.end()) continue;
      d.error(path, "non-optional field '" + k + "' missing", v.where);
    }
    for (std::size_t i = 0; i < v.array.size(); ++i) {
      const Value& e = v.array[i];
      const Spec* chosen = nullptr;
      for (const SpecPtr& s : o_.array) {
        if (s->accepts(e)) {
          chosen = s.get();
          break;
        }
      }
      // A single entry spec reports its own findings: tasks[1] is checked as a Task even when
      // it is not quite one.
      if (chosen == nullptr && o_.array.size() == 1 && e.is_table()) chosen = o_.array[0].get();
      if (chosen != nullptr) {
        chosen->check(e, index(path, i), d);
      } else if (array_sealed || !o_.array.empty()) {
        std::string help;
        if (!o_.array.empty()) {
          help = "expected ";
          for (std::size_t j = 0; j < o_.array.size(); ++j) {
            help += (j == 0                     ? ""
                     : j + 1 == o_.array.size() ? " or "
                                                : ", ") +
                    o_.array[j]->expected();
          }
          help += ", got " + (e.is_table() ? e.describe() : "a " + std::string(e.type_name()));
        }
        d.error(path, "illegal array entry #" + std::to_string(i + 1), e.where, help);
      }
    }
    const bool clean = d.count(Severity::Error) == before;
    if (clean && o_.postcheck) o_.postcheck(v, path, d);
    return d.count(Severity::Error) == before;
  }

  TableOptions o_;
  std::vector<std::string> keys_;
};

class ObjectSpec final : public TableSpec {
 public:
  ObjectSpec(std::string cls, TableOptions o) : TableSpec(std::move(o)), cls_(std::move(cls)) {}

  bool check(const Value& v, const std::string& path, Diagnostics& d) const override {
    if (!v.is_table()) {
      d.error(path, "not " + a(cls_) + " but a " + std::string(v.type_name()), v.where,
              "write " + cls_ + "{...}");
      return false;
    }
    if (v.cls != cls_) {
      d.error(
          path,
          "not " + a(cls_) + " but " + (v.cls.empty() ? std::string("a plain table") : a(v.cls)),
          v.where, "write " + cls_ + "{...}");
      return false;
    }
    return check_table(v, path, d);
  }
  bool accepts(const Value& v) const override { return v.is_table() && v.cls == cls_; }
  std::string expected() const override { return cls_ + "{...}"; }
  SpecInfo info() const override {
    SpecInfo i;
    i.kind = SpecInfo::Kind::Object;
    i.cls = cls_;
    i.table = &o_;
    return i;
  }

 private:
  std::string cls_;
};

}  // namespace

SpecPtr String() { return std::make_shared<StringSpec>(); }
SpecPtr Number(NumberOptions options) { return std::make_shared<NumberSpec>(options); }
SpecPtr Bool() { return std::make_shared<BoolSpec>(); }
SpecPtr Enum(std::vector<std::string> values) {
  return std::make_shared<EnumSpec>(std::move(values));
}
SpecPtr Any() { return std::make_shared<AnySpec>(); }
SpecPtr Table(TableOptions options) { return std::make_shared<TableSpec>(std::move(options)); }
SpecPtr Object(std::string cls, TableOptions options) {
  return std::make_shared<ObjectSpec>(std::move(cls), std::move(options));
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string index(const std::string& path, std::size_t i0) {
  return path + "[" + std::to_string(i0 + 1) + "]";
}

}  // namespace itasc::meta
