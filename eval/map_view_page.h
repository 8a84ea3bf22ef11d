// The 3D view's page (index.html, with {{title}} to fill) and its script
// (view.js), from eval/map_view_page/ at build time.
#pragma once

namespace proca {

const char* MapViewPageHtml();
const char* MapViewPageScript();

}  // namespace proca
