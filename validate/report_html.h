// report.html from report.md: the same content as one self-contained page, its plots inline.
#pragma once

#include <map>
#include <string>

namespace ringsim {

// Enough markdown for what the report writes: headings, tables (with a column-group row from a
// `<!-- column groups: NAME N, ... -->` line before them), images, paragraphs, lists, **bold**.
// `svgs`: image path -> SVG text, drawn inline as a <figure> with the image's alt text as its
// caption. The "**Answer:**" paragraph is the page's headline (class "headline").
std::string MarkdownToHtml(const std::string& md, const std::map<std::string, std::string>& svgs);

}  // namespace ringsim
