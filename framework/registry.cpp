#include "fchps/framework/registry.hpp"

#include "fchps/framework/text.hpp"

namespace fchps {

ComponentType& ComponentRegistry::add(std::string name, std::string help, Maker make, std::vector<std::string> required) {
  auto build = [make = std::move(make)](const std::string& instance, const GivenValues&, const std::string&) {
    return make(instance);
  };
  return insert({std::move(name), std::move(help), {}, std::move(required), std::move(build), {}});
}

ComponentType& ComponentRegistry::insert(ComponentType type) {
  if (find(type.name)) throw std::logic_error("component type '" + type.name + "' registered twice");
  types_.push_back(std::move(type));
  return types_.back();
}

const ComponentType* ComponentRegistry::find(const std::string& name) const {
  for (const auto& t : types_)
    if (t.name == name) return &t;
  return nullptr;
}

std::vector<std::string> ComponentRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& t : types_) out.push_back(t.name);
  return out;
}

const ComponentType& ComponentRegistry::at(const std::string& name) const {
  if (const ComponentType* t = find(name)) return *t;
  std::string message = "unknown component type '" + name + "'";
  const auto near = close_matches(name, names());
  message += near.empty() ? " (see fchps types)" : "; did you mean " + join_names(near) + "?";
  throw SettingError(message);
}

SystemType& SystemRegistry::insert(SystemType type) {
  if (find(type.name)) throw std::logic_error("system '" + type.name + "' registered twice");
  systems_.push_back(std::move(type));
  return systems_.back();
}

const SystemType* SystemRegistry::find(const std::string& name) const {
  for (const auto& s : systems_)
    if (s.name == name) return &s;
  return nullptr;
}

const SystemType& SystemRegistry::at(const std::string& name) const {
  if (const SystemType* s = find(name)) return *s;
  std::vector<std::string> names;
  for (const auto& s : systems_) names.push_back(s.name);
  std::string message = "unknown system '" + name + "'";
  const auto near = close_matches(name, names);
  message += near.empty() ? " (known: " + join_names(names, 30) + ")" : "; did you mean " + join_names(near) + "?";
  throw SettingError(message);
}

}  // namespace fchps
