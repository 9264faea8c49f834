// doctest's main, built once and linked into every test executable.
//
// One change to doctest's own main: a run whose filters select no test case fails. ctest
// runs each case through --test-case=<name>; a name that doctest's filter syntax cuts (a
// ';' in the name did) would otherwise select nothing and pass without running.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>

namespace {

unsigned g_selected_cases = 0;
bool g_run_ended = false;

// Listens for the end of the run and keeps the number of cases that passed the filters.
struct SelectedCaseCount : doctest::IReporter {
  explicit SelectedCaseCount(const doctest::ContextOptions&) {}
  void report_query(const doctest::QueryData&) override {}
  void test_run_start() override {}
  void test_run_end(const doctest::TestRunStats& s) override {
    g_selected_cases = s.numTestCasesPassingFilters;
    g_run_ended = true;
  }
  void test_case_start(const doctest::TestCaseData&) override {}
  void test_case_reenter(const doctest::TestCaseData&) override {}
  void test_case_end(const doctest::CurrentTestCaseStats&) override {}
  void test_case_exception(const doctest::TestCaseException&) override {}
  void subcase_start(const doctest::SubcaseSignature&) override {}
  void subcase_end() override {}
  void log_assert(const doctest::AssertData&) override {}
  void log_message(const doctest::MessageData&) override {}
  void test_case_skipped(const doctest::TestCaseData&) override {}
};

REGISTER_LISTENER("selected_case_count", 1, SelectedCaseCount);

}  // namespace

int main(int argc, char** argv) {
  doctest::Context context(argc, argv);
  const int rc = context.run();
  if (context.shouldExit()) return rc;  // --help, --list-test-cases and other queries
  if (rc == 0 && g_run_ended && g_selected_cases == 0) {
    std::fprintf(stderr, "test_main: no test case matches the filters (a name cut by doctest's filter syntax?)\n");
    return 1;
  }
  return rc;
}
