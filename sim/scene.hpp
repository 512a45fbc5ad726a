#pragma once
// Scene files: a TOML document validated against one schema table, so that every key has a
// type, a default, a range and a line of documentation, and `--set` goes through the same gate.
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "sim/contact_law.hpp"

namespace couette {

// One-line, user-facing error: "FILE: section.key: reason". Exit code 2 at the command line.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using SceneValue = std::variant<bool, long long, double, std::string>;

struct SceneKey {
  std::string name;    // "section.key"
  SceneValue fallback; // the documented default; its alternative is the key's type
  std::string doc;
};

// The schema: every key a scene may set.
const std::vector<SceneKey>& scene_schema();

struct Scene {
  std::string source = "<defaults>"; // file it was read from, for messages
  std::map<std::string, SceneValue> values;

  // Typed access to a key of the schema (throws std::logic_error for a key not in it).
  double num(const std::string& key) const;
  long long integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  const std::string& str(const std::string& key) const;

  // Sets "section.key" from text as written on a command line (`--set run.steps=100`),
  // parsed as a TOML value; a bare word is taken as a string. Validates the whole scene.
  void set(const std::string& assignment);
  void set_value(const std::string& key, SceneValue v); // validates the whole scene
  // Every assignment, then one validation of the result (nothing changed if it fails), so that
  // a rule between keys holds for the whole list (`--set run.integrator=gear --set
  // run.dt_over_tc=0.02` passes although Gear's limit is below the default dt).
  void set_all(const std::vector<std::string>& assignments);

  // Derived views
  std::string type() const { return str("scene.type"); }
  Material material() const; // e is the bare relation's (bare_restitution of material.normal)
  NormalLaw normal_law() const;
  Integrator integrator() const;

  // Checks every range and cross-key rule; throws SceneError naming the key.
  void validate() const;

private:
  void assign(const std::string& assignment, bool check);
};

Scene default_scene();
Scene load_scene(const std::string& path); // throws SceneError
Scene parse_scene(const std::string& toml_text, const std::string& source);
// The schema as a human-readable table (for `couette keys`).
std::string describe_schema();

} // namespace couette
