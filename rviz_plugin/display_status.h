// The statuses of one display, and a console line each time the display as a
// whole changes level or, while not Ok, the entries that make it so change,
// so that a log (tests, a headless run) shows when it becomes Ok and why not:
//   visualloc_rviz: TagMapDisplay "Tags": status Ok (Map: 24 tags from /visualloc_node/tag_map; ...)
// Call from the GUI thread only (the displays' callbacks run there).
#pragma once

#include <map>
#include <string>

#ifndef Q_MOC_RUN
#include <rviz/display.h>
#include <rviz/properties/status_property.h>
#endif

namespace visualloc_rviz {

class DisplayStatus {
 public:
  // display: not owned, outlives this. class_name: for the console line.
  DisplayStatus(rviz::Display* display, std::string class_name)
      : display_(display), class_name_(std::move(class_name)) {}

  // Sets (or replaces) the status entry `name`; forwards to the display only
  // on a change, and logs when the overall level changes.
  void set(rviz::StatusProperty::Level level, const std::string& name, const std::string& text);
  void remove(const std::string& name);
  // Forgets every entry (after rviz::Display::reset() has cleared them).
  void clear();

  rviz::StatusProperty::Level overall() const;

 private:
  struct Entry {
    rviz::StatusProperty::Level level;
    std::string text;
  };
  void logIfLevelChanged();

  rviz::Display* display_;
  std::string class_name_;
  std::map<std::string, Entry> entries_;
  std::string logged_;  // level and worst entries of the last line logged
};

}  // namespace visualloc_rviz
