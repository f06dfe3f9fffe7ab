#include "validate/report_html.h"

#include <vector>

namespace ringsim {
namespace {

const char kPageHead[] =
    "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ringsim report</title>"
    "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
    "padding:3px 8px;text-align:right}th{background:#eee}th.group{background:#ddd;text-align:center}"
    "p.headline{font-size:1.15em;background:#f4f8fb;border-left:4px solid #0072b2;padding:0.5em 0.8em}"
    "table{font-size:0.9em}figure{margin:1em 0}figcaption{font-size:0.9em;color:#333;max-width:640px}"
    "</style></head><body>\n";

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

// Escaped text with **bold** (the only inline markup the report writes).
std::string Inline(const std::string& s) {
  const std::string e = Escape(s);
  std::string o;
  bool bold = false;
  for (size_t i = 0; i < e.size(); ++i) {
    if (e.compare(i, 2, "**") == 0) {
      o += bold ? "</b>" : "<b>";
      bold = !bold;
      ++i;
    } else {
      o += e[i];
    }
  }
  return o;
}

bool StartsWith(const std::string& line, const char* prefix) { return line.rfind(prefix, 0) == 0; }

// `<!-- column groups: NAME N, NAME N -->`: the header cells over a table's columns ("N"
// alone for columns under no group).
std::string ColumnGroupCells(const std::string& line, size_t prefix_size) {
  const std::string list = line.substr(prefix_size, line.rfind(" -->") - prefix_size);
  std::string cells;
  size_t a = 0;
  while (a < list.size()) {
    size_t b = list.find(", ", a);
    if (b == std::string::npos) b = list.size();
    const std::string item = list.substr(a, b - a);
    const size_t space = item.rfind(' ');
    const std::string name = space == std::string::npos ? "" : item.substr(0, space);
    const std::string span = space == std::string::npos ? item : item.substr(space + 1);
    cells += "<th colspan=\"" + Escape(span) + "\" class=\"group\">" + Escape(name) + "</th>";
    a = b + 2;
  }
  return cells;
}

// The cells of a markdown table line, trimmed.
std::vector<std::string> TableCells(const std::string& line) {
  std::vector<std::string> cells;
  size_t a = 1;
  while (a < line.size()) {
    const size_t b = line.find('|', a);
    if (b == std::string::npos) break;
    std::string c = line.substr(a, b - a);
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(' ') + 1);
    cells.push_back(c);
    a = b + 1;
  }
  return cells;
}

// `![caption](src)`: the inline SVG in a figure with its caption, or an <img> for another file.
std::string ImageHtml(const std::string& line, const std::map<std::string, std::string>& svgs) {
  const size_t open = line.find("](");
  const std::string alt = line.substr(2, open - 2);
  const std::string src = line.substr(open + 2, line.size() - open - 3);
  const auto svg = svgs.find(src);
  if (svg == svgs.end()) return "<p><img src=\"" + Escape(src) + "\" alt=\"" + Escape(alt) + "\"></p>\n";
  return "<figure class=\"plot\" data-src=\"" + Escape(src) + "\">\n" + svg->second + "<figcaption>" + Escape(alt) +
         "</figcaption></figure>\n";
}

// The page, line by line: open tables and lists are closed by the first line not theirs.
class HtmlPage {
 public:
  explicit HtmlPage(const std::map<std::string, std::string>& svgs) : svgs_(svgs), html_(kPageHead) {}

  void Add(const std::string& line) {
    const char kGroups[] = "<!-- column groups: ";
    if (StartsWith(line, kGroups)) {
      pending_groups_ = ColumnGroupCells(line, sizeof kGroups - 1);
      return;
    }
    const bool table_line = !line.empty() && line[0] == '|';
    if (!table_line) CloseTable();
    if (!StartsWith(line, "- ")) CloseList();
    if (table_line) return AddTableLine(line);
    html_ += BlockHtml(line);
  }

  std::string Finish() {
    CloseTable();
    CloseList();
    return html_ + "</body></html>\n";
  }

 private:
  void CloseTable() {
    if (in_table_) html_ += "</table>\n";
    in_table_ = false;
  }
  void CloseList() {
    if (in_list_) html_ += "</ul>\n";
    in_list_ = false;
  }

  void AddTableLine(const std::string& line) {
    if (!in_table_) {
      html_ += "<table>\n";
      if (!pending_groups_.empty()) html_ += "<tr>" + pending_groups_ + "</tr>\n";
      pending_groups_.clear();
      in_table_ = true;
      table_row_ = 0;
    }
    // The header's rule line (|---|---|) draws nothing.
    if (line.find("---") != std::string::npos && line.find_first_not_of("|-: ") == std::string::npos) return;
    const char* cell = table_row_ == 0 ? "th" : "td";
    html_ += "<tr>";
    for (const auto& c : TableCells(line)) html_ += std::string("<") + cell + ">" + Inline(c) + "</" + cell + ">";
    html_ += "</tr>\n";
    ++table_row_;
  }

  std::string BlockHtml(const std::string& line) {
    if (StartsWith(line, "### ")) return "<h3>" + Inline(line.substr(4)) + "</h3>\n";
    if (StartsWith(line, "## ")) return "<h2>" + Inline(line.substr(3)) + "</h2>\n";
    if (StartsWith(line, "# ")) return "<h1>" + Inline(line.substr(2)) + "</h1>\n";
    if (StartsWith(line, "![")) return ImageHtml(line, svgs_);
    if (StartsWith(line, "- ")) {
      const std::string open = in_list_ ? "" : "<ul>\n";
      in_list_ = true;
      return open + "<li>" + Inline(line.substr(2)) + "</li>\n";
    }
    if (StartsWith(line, "**Answer:**")) return "<p class=\"headline\">" + Inline(line) + "</p>\n";
    return line.empty() ? "" : "<p>" + Inline(line) + "</p>\n";
  }

  const std::map<std::string, std::string>& svgs_;
  std::string html_;
  std::string pending_groups_;  // the column-group header row of the next table
  bool in_table_ = false, in_list_ = false;
  int table_row_ = 0;
};

}  // namespace

std::string MarkdownToHtml(const std::string& md, const std::map<std::string, std::string>& svgs) {
  HtmlPage page(svgs);
  size_t pos = 0;
  while (pos < md.size()) {
    size_t end = md.find('\n', pos);
    if (end == std::string::npos) end = md.size();
    page.Add(md.substr(pos, end - pos));
    pos = end + 1;
  }
  return page.Finish();
}

}  // namespace ringsim
