"""The study as a product: the seed paper's tables as config files, run as hydra multirun
jobs, written with the paper's figures beside ours, and each finding judged.

``recipes/study.py table=<name>`` (or ``table=all``) runs and writes a table; the pieces:
:mod:`~torchnav.study.tables` (the table files of ``conf/study/table/``),
:mod:`~torchnav.study.plan` (rows -> jobs and run folders), :mod:`~torchnav.study.jobs`
(train-or-resume, evaluate), :mod:`~torchnav.study.status` (done / partial / missing),
:mod:`~torchnav.study.row_results` (pooled metrics, paired differences, learning check),
:mod:`~torchnav.study.paper_values`, :mod:`~torchnav.study.table_writer`,
:mod:`~torchnav.study.findings`, :mod:`~torchnav.study.outcome_flows` (failure breakdown,
outcome flows, funnel), :mod:`~torchnav.study.sankey` (Sankey HTML and PNG),
:mod:`~torchnav.study.forest_plot` and :mod:`~torchnav.study.results_doc`.
See docs/study.md.
"""
