#include "inspect/mcap_schemas.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace aben::inspect {
namespace {

const std::string& file_text(const std::string& key, const std::string& wanted_by) {
  const auto& files = embedded_schema_files();
  const auto it = files.find(key);
  if (it == files.end())
    throw std::invalid_argument("no schema source '" + key + "' (wanted by " + wanted_by +
                                "; the files compiled in come from idl/, ros/aben_msgs/msg/ and "
                                "tools/inspect/ros2_msg/)");
  return it->second;
}

// "FetchQuery" -> "fetch_query": idl/ names each file after its top-level type.
std::string snake_case(std::string_view name) {
  std::string out;
  for (const char c : name) {
    if (std::isupper(static_cast<unsigned char>(c))) {
      if (!out.empty()) out += '_';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// `key`'s text with its #include "x.idl" lines replaced by x's text (resolved likewise, each file
// once, relative to the including file's folder) and the other preprocessor lines dropped.
void inline_idl(const std::string& key, std::set<std::string>& done, std::string& out) {
  if (!done.insert(key).second) return;
  const std::string folder = key.substr(0, key.rfind('/') + 1);
  std::istringstream in(file_text(key, "an #include"));
  std::string line;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.rfind("#include", 0) == 0) {
      const auto open = t.find('"'), close = t.rfind('"');
      if (open == std::string::npos || close <= open)
        throw std::invalid_argument(key + ": only #include \"file\" is understood: " + t);
      inline_idl(folder + t.substr(open + 1, close - open - 1), done, out);
    } else if (!t.empty() && t[0] == '#') {
      continue;  // include guards: every file is inlined once anyway
    } else {
      out += line + "\n";
    }
  }
}

const std::set<std::string, std::less<>> kRosPrimitives{
    "bool",  "byte",   "char",  "float32", "float64", "int8",    "uint8", "int16",   "uint16",
    "int32", "uint32", "int64", "uint64",  "string",  "wstring", "time",  "duration"};

// The message types a .msg text uses, as "pkg/Name", in the order they first appear.
std::vector<std::string> msg_dependencies(const std::string& text, const std::string& package) {
  std::vector<std::string> deps;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::string t = trim(line.substr(0, line.find('#')));
    if (t.empty()) continue;
    std::string type = t.substr(0, t.find_first_of(" \t"));
    type = type.substr(0, type.find('['));   // arrays: T[], T[3], T[<=3]
    type = type.substr(0, type.find("<="));  // bounded strings: string<=10
    if (kRosPrimitives.count(type)) continue;
    std::string dep;
    if (const auto slash = type.find('/'); slash == std::string::npos)
      dep = package + "/" + type;  // a type of the same package
    else if (const auto msg = type.find("/msg/"); msg != std::string::npos)
      dep = type.substr(0, msg) + "/" + type.substr(msg + 5);
    else
      dep = type;
    if (std::find(deps.begin(), deps.end(), dep) == deps.end()) deps.push_back(dep);
  }
  return deps;
}

// "pkg/msg/Name" or "pkg/Name" -> "pkg/Name".
std::string short_ros_name(std::string_view ros_type) {
  std::string t(ros_type);
  if (const auto msg = t.find("/msg/"); msg != std::string::npos)
    t = t.substr(0, msg) + "/" + t.substr(msg + 5);
  if (t.find('/') == std::string::npos)
    throw std::invalid_argument("'" + t + "' is not a ROS type (pkg/msg/Name)");
  return t;
}

void append_msg(const std::string& type, std::set<std::string>& seen, std::string& out, int depth) {
  if (depth > 32) throw std::invalid_argument("ROS message definitions nest deeper than 32 at " + type);
  const std::string& text = file_text("msg/" + type, type);
  out += text;
  for (const auto& dep : msg_dependencies(text, type.substr(0, type.find('/')))) {
    if (!seen.insert(dep).second) continue;
    out += "\n" + std::string(80, '=') + "\nMSG: " + dep + "\n";
    append_msg(dep, seen, out, depth + 1);
  }
}

}  // namespace

std::string omgidl_schema(std::string_view idl_type) {
  const auto sep = idl_type.rfind("::");
  const std::string name(sep == std::string_view::npos ? idl_type : idl_type.substr(sep + 2));
  std::set<std::string> done;
  std::string out;
  inline_idl("idl/" + snake_case(name) + ".idl", done, out);
  return out;
}

std::string ros2msg_schema(std::string_view ros_type) {
  const std::string type = short_ros_name(ros_type);
  std::set<std::string> seen{type};
  std::string out;
  append_msg(type, seen, out, 0);
  return out;
}

std::string ros_type_of(std::string_view dds_type) {
  std::string t(dds_type);
  if (const auto dds = t.find("::dds_::"); dds != std::string::npos) t.erase(dds, 6);  // keep one "::"
  if (!t.empty() && t.back() == '_') t.pop_back();
  std::string out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += t[i];
    }
  }
  return out;
}

std::string offered_qos_profiles(const dds::Qos& qos) {
  auto duration = [](const char* name) { return std::string("  ") + name + ":\n    sec: 0\n    nsec: 0\n"; };
  std::string y;
  y += "- history: " + std::string(qos.is_keep_all() ? "2" : "1") + "\n";
  y += "  depth: " + std::to_string(qos.is_keep_all() ? 0 : qos.history_depth()) + "\n";
  y += "  reliability: " + std::string(qos.is_reliable() ? "1" : "2") + "\n";
  y += "  durability: " + std::string(qos.is_transient_local() ? "1" : "2") + "\n";
  y += duration("deadline") + duration("lifespan");
  y += "  liveliness: 1\n";
  y += duration("liveliness_lease_duration");
  y += "  avoid_ros_namespace_conventions: false";
  return y;
}

}  // namespace aben::inspect
