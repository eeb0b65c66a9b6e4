#include "page.hpp"

#include <cmath>
#include <fmt/format.h>

#include "flyloc/report/html.hpp"
#include "flyloc/report/svg.hpp"

namespace flyloc::report {

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace page {
namespace {

constexpr const char* kCss = R"(
:root{--ink:#1d1d1f;--muted:#5f6368;--rule:#d9d9de;--hl:#e69f00}
body{font:14px/1.45 "DejaVu Sans",Arial,sans-serif;color:var(--ink);margin:0;background:#f6f6f8}
main{max-width:1240px;margin:0 auto;padding:12px 20px 40px}
header h1{font-size:22px;margin:14px 0 2px} header p{margin:2px 0;color:var(--muted)}
h2{font-size:18px;margin:26px 0 8px;border-bottom:1px solid var(--rule);padding-bottom:3px}
h3{font-size:15px;margin:18px 0 6px}
section{background:#fff;border:1px solid var(--rule);border-radius:6px;padding:4px 16px 14px;margin-top:14px}
nav a{margin-right:14px;color:#0b5cad}
svg{max-width:100%;height:auto}
table{border-collapse:collapse;margin:6px 0 10px;font-size:13px}
th,td{border:1px solid var(--rule);padding:3px 8px;text-align:right;vertical-align:top}
th{background:#f0f0f3;font-weight:600} td.l,th.l{text-align:left}
caption{caption-side:top;text-align:left;color:var(--muted);padding-bottom:3px}
.kv th{text-align:left;width:210px} .kv td{text-align:left}
.status-ok{color:#00704a;font-weight:600} .status-bad{color:#b3261e;font-weight:600}
.target{display:flex;flex-wrap:wrap;gap:18px;align-items:flex-start} .target>div{flex:1 1 540px;max-width:620px}
.kv td{max-width:380px}
.note{color:var(--muted);font-size:12.5px;max-width:1000px}
.strip{display:grid;grid-template-columns:repeat(auto-fill,minmax(370px,1fr));gap:10px}
figure.frame{margin:0;border:2px solid transparent;border-radius:4px;background:#fafafa}
figure.frame.used{border-color:#d55e00}
figure.frame.missed{border-style:dashed;border-color:#888}
figure.frame svg{display:block;width:100%;height:auto}
figcaption{font-size:12px;padding:2px 6px;color:var(--muted)}
.badge{display:inline-block;font-size:11px;padding:0 5px;border-radius:3px;margin-left:4px;color:#fff;background:#d55e00}
.badge.missed{background:#777} .badge.rejected{background:#cc79a7}
figure.frame.hl{outline:3px solid var(--hl)}
.camera.hl{fill:var(--hl);stroke:var(--hl);stroke-width:5}
.ray.hl,.ray-other.hl{visibility:visible;stroke:var(--hl);stroke-width:2.5;stroke-dasharray:none}
.cell.hl{stroke:var(--hl);stroke-width:3}
footer{color:var(--muted);font-size:12px;margin-top:24px}
)";

// Runs first: records script errors on <html data-errors>, which a headless browser's
// --dump-dom shows (tests/e2e/report_test.cpp).
constexpr const char* kErrorRecorder =
    "window.addEventListener('error',function(e){var r=document.documentElement;"
    "r.setAttribute('data-errors',(r.getAttribute('data-errors')||'')+(e.message||'error')+'\\n');});";

// Hovering anything with data-frame (a thumbnail, a camera mark, a timeline cell) highlights
// every element of that frame: the map shows its camera and ray.
constexpr const char* kHover = R"(
(function(){
  var root=document.documentElement;
  function mark(f,on){
    var els=document.querySelectorAll('[data-frame="'+f+'"]');
    for(var i=0;i<els.length;i++){els[i].classList.toggle('hl',on);}
  }
  var all=document.querySelectorAll('[data-frame]');
  for(var i=0;i<all.length;i++){
    (function(e){
      var f=e.getAttribute('data-frame');
      e.addEventListener('mouseenter',function(){mark(f,true);});
      e.addEventListener('mouseleave',function(){mark(f,false);});
    })(all[i]);
  }
  window.addEventListener('load',function(){root.setAttribute('data-load-ms',String(Math.round(performance.now())));});
  root.setAttribute('data-ready','1');
})();
)";

}  // namespace

std::string document(std::string_view title, std::string_view body) {
  return fmt::format(
      "<!DOCTYPE html>\n<html lang='en'>\n<head>\n<meta charset='utf-8'>\n"
      "<meta name='viewport' content='width=device-width, initial-scale=1'>\n"
      "<meta name='generator' content='flyloc {}'>\n<title>{}</title>\n<script>{}</script>\n<style>{}</style>\n"
      "</head>\n<body>\n<main>\n{}<footer>Written by flyloc {} (docs/report.md).</footer>\n</main>\n"
      "<script>{}</script>\n</body>\n</html>\n",
      version(), xml_escape(title), kErrorRecorder, kCss, body, version(), kHover);
}

Cell text(std::string_view t, std::string_view cls) { return {xml_escape(t), std::string(cls)}; }
Cell raw(std::string html, std::string_view cls) { return {std::move(html), std::string(cls)}; }

std::string table(std::string_view cls, const std::vector<std::string>& header,
                  const std::vector<std::vector<Cell>>& rows, std::string_view caption) {
  std::string s = fmt::format("<table class='{}'>\n", cls);
  if (!caption.empty()) s += fmt::format("<caption>{}</caption>\n", xml_escape(caption));
  if (!header.empty()) {
    s += "<thead><tr>";
    for (std::size_t i = 0; i < header.size(); ++i) {
      const bool left = i == 0 || (!rows.empty() && i < rows[0].size() && rows[0][i].cls == "l");
      s += fmt::format("<th{}>{}</th>", left ? " class='l'" : "", xml_escape(header[i]));
    }
    s += "</tr></thead>\n";
  }
  s += "<tbody>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) {
      const std::string cls_attr = r[i].cls.empty() ? (i == 0 ? " class='l'" : "") : fmt::format(" class='{}'", r[i].cls);
      s += fmt::format("<td{}>{}</td>", cls_attr, r[i].html);
    }
    s += "</tr>\n";
  }
  return s + "</tbody>\n</table>\n";
}

std::string fixed(double v, int digits) { return std::isfinite(v) ? num(v, digits) : "–"; }
std::string percent(double f) { return std::isfinite(f) ? num(100 * f, 1) + " %" : "–"; }

}  // namespace page
}  // namespace flyloc::report
