"""`attractor bench report`: the results pages under docs/results/, rendered from the
benches' JSON kept in docs/results/data/ (never from typed numbers).

One module per page (`accuracy`, `robots`, `dmp`, `loop`, `scaling`; the accuracy page
joins `examples`, `systems` and `lasa`, the loop page `speed`), the summary and the index
(`summary`, `index`), their list (`pages`), and what they share: the loaded data (`data`),
Markdown tables and numbers (`markdown`), the provenance and command lines under each
table (`source`) and the figures (`figures`).
"""
