# report.html, bake --preview and the batch's index.html (report/, cli/preview_folder.c).
mb_add_cli_test(cli_report ${CMAKE_CURRENT_SOURCE_DIR}/cli_report.sh)
# The page in a real browser: Debian's chromium driven by playwright-core (web/), served on
# localhost and opened from file://. No chromium is a failure, not a skip: setup installs it.
mb_add_cli_test(cli_report_browser ${CMAKE_CURRENT_SOURCE_DIR}/cli_report_browser.sh)
set_tests_properties(cli_report_browser PROPERTIES TIMEOUT 180)
