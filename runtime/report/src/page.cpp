// HTML report pages: escaped text, images and links made relative to the page, tables with
// their CSV, and <video> players for movie links.
#include "tess/report/page.hpp"

#include <cctype>
#include <cstdio>
#include <stdexcept>

#include "io.hpp"

namespace tess::report {
namespace {

const char* kStyle =
    "body{font-family:-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;max-width:1040px;"
    "margin:2em auto;padding:0 1em;color:#222;line-height:1.45}"
    "h1{font-size:1.7em;border-bottom:1px solid #ddd;padding-bottom:.3em}"
    "h2{font-size:1.3em;margin-top:1.8em}figure{margin:1.2em 0}"
    "figure img{max-width:100%;border:1px solid #eee}"
    "figcaption{color:#555;font-size:.92em;margin-top:.3em}"
    "table{border-collapse:collapse;margin:.8em 0;font-size:.92em}"
    "th,td{border:1px solid #ddd;padding:.3em .7em;text-align:left}"
    "th{background:#f4f4f4}tr:nth-child(even) td{background:#fafafa}"
    ".csv{font-size:.85em}video{max-width:320px;margin:.3em .6em .3em 0}";

bool is_url(const std::string& s) {
  const size_t colon = s.find("://");
  return colon != std::string::npos && colon > 0 && s.find('/') > colon;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Path as written into the page: relative to the page's folder, percent-encoded.
std::string href(const std::string& path, const std::filesystem::path& page_dir) {
  std::string p = path;
  if (!is_url(p) && std::filesystem::path(p).is_absolute() && !page_dir.empty()) {
    p = std::filesystem::path(p).lexically_relative(page_dir).generic_string();
  }
  if (is_url(p)) return html_escape(p);
  std::string out;
  for (unsigned char c : p) {
    if (std::isalnum(c) || std::string("-._~/").find(char(c)) != std::string::npos) {
      out += char(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

Page::Page(std::string title) : title_(std::move(title)) {}

void Page::heading(const std::string& text, int level) {
  if (level < 2 || level > 4) {
    throw std::invalid_argument("Page::heading '" + text + "': level " + std::to_string(level) +
                                " is outside 2..4 (the page title is the only level 1)");
  }
  Block b;
  b.kind = Block::heading;
  b.level = level;
  b.text = text;
  blocks_.push_back(b);
}

void Page::paragraph(const std::string& text) {
  Block b;
  b.kind = Block::paragraph;
  b.text = text;
  blocks_.push_back(b);
}

void Page::image(const std::string& path, const std::string& caption) {
  if (path.empty()) throw std::invalid_argument("Page::image: empty path");
  Block b;
  b.kind = Block::image;
  b.path = path;
  b.text = caption;
  blocks_.push_back(b);
}

void Page::table(const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows, const std::string& csv) {
  if (header.empty()) throw std::invalid_argument("Page::table: empty header");
  for (size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != header.size()) {
      throw std::invalid_argument("Page::table: row " + std::to_string(r) + " has " +
                                  std::to_string(rows[r].size()) + " cells, the header has " +
                                  std::to_string(header.size()));
    }
  }
  Block b;
  b.kind = Block::table;
  b.header = header;
  b.rows = rows;
  b.path = csv;
  blocks_.push_back(b);
}

void Page::links(const std::vector<Link>& links) {
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].href.empty()) {
      throw std::invalid_argument("Page::links: link " + std::to_string(i) + " ('" +
                                  links[i].label + "') has an empty href");
    }
  }
  Block b;
  b.kind = Block::links;
  b.items = links;
  blocks_.push_back(b);
}

std::string Page::html(const std::filesystem::path& page_dir) const {
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                  html_escape(title_) + "</title>\n<style>" + kStyle +
                  "</style>\n</head>\n<body>\n<h1>" + html_escape(title_) + "</h1>\n";
  for (const Block& b : blocks_) {
    switch (b.kind) {
      case Block::heading: {
        const std::string l = std::to_string(b.level);
        h += "<h" + l + ">" + html_escape(b.text) + "</h" + l + ">\n";
        break;
      }
      case Block::paragraph:
        h += "<p>" + html_escape(b.text) + "</p>\n";
        break;
      case Block::image:
        h += "<figure><img src=\"" + href(b.path, page_dir) + "\" alt=\"" +
             html_escape(b.text.empty() ? b.path : b.text) + "\">";
        if (!b.text.empty()) h += "<figcaption>" + html_escape(b.text) + "</figcaption>";
        h += "</figure>\n";
        break;
      case Block::table:
        h += "<table>\n<tr>";
        for (const std::string& c : b.header) h += "<th>" + html_escape(c) + "</th>";
        h += "</tr>\n";
        for (const auto& row : b.rows) {
          h += "<tr>";
          for (const std::string& c : row) h += "<td>" + html_escape(c) + "</td>";
          h += "</tr>\n";
        }
        h += "</table>\n";
        if (!b.path.empty()) {
          h += "<p class=\"csv\"><a href=\"" + href(b.path, page_dir) + "\">" +
               html_escape(std::filesystem::path(b.path).filename().string()) + "</a> (CSV)</p>\n";
        }
        break;
      case Block::links:
        h += "<ul>\n";
        for (const Link& k : b.items) {
          const std::string u = href(k.href, page_dir);
          const std::string label = html_escape(k.label.empty() ? k.href : k.label);
          h += "<li>";
          if (ends_with(k.href, ".mp4") || ends_with(k.href, ".webm")) {
            h += "<video controls preload=\"none\" src=\"" + u + "\"></video><br>";
          }
          h += "<a href=\"" + u + "\">" + label + "</a></li>\n";
        }
        h += "</ul>\n";
        break;
    }
  }
  return h + "</body>\n</html>\n";
}

void Page::write(const std::string& path) const {
  const std::filesystem::path dir =
      std::filesystem::absolute(std::filesystem::path(path)).parent_path();
  detail::write_file_atomic(path, html(dir));
}

}  // namespace tess::report
