// HTML report pages: headings, paragraphs, images, tables (with a link to their CSV) and links
// to files (videos get a <video> player), all text escaped, written atomically.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace tess::report {

struct Link {
  std::string label = {},
              href = {};  // href: relative, or absolute (made relative to the page on write)
};

class Page {
 public:
  explicit Page(std::string title);

  void heading(const std::string& text, int level = 2);  // level 2..4
  void paragraph(const std::string& text);
  void image(const std::string& path, const std::string& caption = "");
  // rows must each have header.size() cells; csv (optional) is linked under the table.
  void table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows, const std::string& csv = "");
  void links(const std::vector<Link>& links);  // .mp4 / .webm links become players

  // The page as HTML; absolute paths are written relative to page_dir.
  std::string html(const std::filesystem::path& page_dir) const;
  void write(const std::string& path) const;

 private:
  struct Block {
    enum Kind { heading, paragraph, image, table, links } kind = heading;
    int level = 0;
    std::string text = {}, path = {};
    std::vector<std::string> header = {};
    std::vector<std::vector<std::string>> rows = {};
    std::vector<Link> items = {};
  };
  std::string title_ = {};
  std::vector<Block> blocks_ = {};
};

// Text with & < > " ' replaced by entities.
std::string html_escape(const std::string& text);

}  // namespace tess::report
