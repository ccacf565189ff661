# The course site: test the workbook, build the book, publish build/html/ to GitHub Pages.
# It runs the README's two commands in the same kind of machine as CI (Debian 12, Python 3.11,
# Debian's chromium for the browser checks, bubblewrap for the grader's sandbox tests, which skip where a
# container forbids its namespaces); make creates the pinned environment itself.
name: book

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    runs-on: ubuntu-latest
    container: debian:bookworm
    steps:
      - name: Tools of the machine
        run: |
          apt-get update -qq
          DEBIAN_FRONTEND=noninteractive apt-get install -y -qq git make python3 python3-venv chromium bubblewrap
      - uses: actions/checkout@v4
      - name: make test
        run: make test
      - name: make book
        run: make book
      - uses: actions/upload-pages-artifact@v3
        with:
          path: build/html

  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
