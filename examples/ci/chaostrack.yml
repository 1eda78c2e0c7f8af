# A GitHub Actions workflow for chaostrack's CI-grade results: build, run the
# scenario suite with its expectations, upload the videos and the reports,
# publish the JUnit file in the checks view, and fail on a regression against
# the last successful run on main (its results, kept as an artifact).
# Copy it to .github/workflows/chaostrack.yml. tests/report/check_workflow.py
# checks that it parses and that every chaostrack command and option in it exists.
name: chaostrack
on:
  push:
    branches: [main]
  pull_request:
permissions:
  contents: read
  checks: write          # the JUnit report
  actions: read          # the baseline artifact of an earlier run
jobs:
  suite:
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - uses: actions/checkout@v4
      - name: Build and run the suite (exit 3 when an expectation fails)
        id: suite
        continue-on-error: true
        run: >-
          ./quickstart run --junit results/junit.xml
          --summary-md "$GITHUB_STEP_SUMMARY"
      - name: Upload the results (videos, plots, report.html, index.html)
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: chaostrack-results
          path: results/
      - name: Publish the JUnit report
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: results/junit.xml
          check_name: chaostrack expectations
      - name: Fetch the baseline (the results of the last successful run on main)
        if: github.event_name == 'pull_request'
        uses: dawidd6/action-download-artifact@v6
        continue-on-error: true
        with:
          workflow: chaostrack.yml
          branch: main
          workflow_conclusion: success
          name: chaostrack-results
          path: baseline/
      - name: Compare against the baseline (exit 3 on a regression beyond 5 %)
        if: github.event_name == 'pull_request' && hashFiles('baseline/index.html') != ''
        run: |
          build/release/tools/chaostrack compare results baseline --tolerance 5% --metric rmse_3d --metric max_error_3d
          cat results/compare.md >> "$GITHUB_STEP_SUMMARY"
      - name: Fail when an expectation failed
        if: steps.suite.outcome == 'failure'
        run: exit 1
