// Minimal JSON output for the tools' --json / --stats (no parsing). Non-finite
// numbers print as null: JSON has no infinity.
#pragma once
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace nmsh {

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { o += '\\'; o += c; }
    else if (static_cast<unsigned char>(c) < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); o += b; }
    else o += c;
  }
  return o + "\"";
}

inline std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// Builds one object: add("key", raw_json_value) in order, str() closes it.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, const std::string& raw) {
    body_ += (body_.empty() ? "" : ", ") + json_string(key) + ": " + raw;
    return *this;
  }
  JsonObject& num(const std::string& key, double x) { return add(key, json_number(x)); }
  JsonObject& integer(const std::string& key, long long x) { return add(key, std::to_string(x)); }
  JsonObject& str(const std::string& key, const std::string& s) { return add(key, json_string(s)); }
  std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

inline std::string json_array(const std::vector<std::string>& raw_items) {
  std::string o = "[";
  for (size_t i = 0; i < raw_items.size(); ++i) o += (i ? ", " : "") + raw_items[i];
  return o + "]";
}

}  // namespace nmsh
