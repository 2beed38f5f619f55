#include "display_status.h"

#include <ros/console.h>

namespace visualloc_rviz {

void DisplayStatus::set(rviz::StatusProperty::Level level, const std::string& name, const std::string& text) {
  auto it = entries_.find(name);
  if (it != entries_.end() && it->second.level == level && it->second.text == text) return;
  entries_[name] = Entry{level, text};
  display_->setStatusStd(level, name, text);
  logIfLevelChanged();
}

void DisplayStatus::remove(const std::string& name) {
  if (entries_.erase(name) == 0) return;
  display_->deleteStatusStd(name);
  logIfLevelChanged();
}

void DisplayStatus::clear() {
  entries_.clear();
  logged_.clear();
}

rviz::StatusProperty::Level DisplayStatus::overall() const {
  rviz::StatusProperty::Level level = rviz::StatusProperty::Ok;
  for (const auto& e : entries_) {
    if (e.second.level > level) level = e.second.level;
  }
  return level;
}

void DisplayStatus::logIfLevelChanged() {
  if (entries_.empty()) return;
  const rviz::StatusProperty::Level level = overall();
  // Ok: every entry; otherwise only the entries at the worst level.
  std::string details, key = std::to_string(static_cast<int>(level));
  for (const auto& e : entries_) {
    if (level != rviz::StatusProperty::Ok && e.second.level != level) continue;
    if (!details.empty()) details += "; ";
    details += e.first + ": " + e.second.text;
    if (level != rviz::StatusProperty::Ok) key += "|" + e.first;
  }
  if (key == logged_) return;
  logged_ = key;
  const std::string name = display_->getName().toStdString();
  switch (level) {
    case rviz::StatusProperty::Ok:
      ROS_INFO("visualloc_rviz: %s \"%s\": status Ok (%s)", class_name_.c_str(), name.c_str(), details.c_str());
      break;
    case rviz::StatusProperty::Warn:
      ROS_WARN("visualloc_rviz: %s \"%s\": status Warn (%s)", class_name_.c_str(), name.c_str(), details.c_str());
      break;
    case rviz::StatusProperty::Error:
      ROS_ERROR("visualloc_rviz: %s \"%s\": status Error (%s)", class_name_.c_str(), name.c_str(),
                details.c_str());
      break;
  }
}

}  // namespace visualloc_rviz
