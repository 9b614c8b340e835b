# report.html, bake --preview and the batch's index.html (report/, cli/preview_folder.c).
mb_add_cli_test(cli_report ${CMAKE_CURRENT_SOURCE_DIR}/cli_report.sh)
# The page in a real browser: Debian's chromium driven by playwright-core (web/), served on
# localhost and opened from file://. No chromium is a failure, not a skip: setup installs it. A
# build without the 3D view, or without playwright-core, skips (exit 77).
mb_add_cli_test(cli_report_browser ${CMAKE_CURRENT_SOURCE_DIR}/cli_report_browser.sh)
set_tests_properties(cli_report_browser PROPERTIES TIMEOUT 480)
# Without web/'s npm packages the library and CLI still configure and compile (a copy of the tree
# without web/node_modules); scripts/test-no-web.sh builds such a copy whole (CI).
mb_add_cli_test(build_no_web ${CMAKE_CURRENT_SOURCE_DIR}/build_no_web.sh)
set_tests_properties(build_no_web PROPERTIES TIMEOUT 300)
