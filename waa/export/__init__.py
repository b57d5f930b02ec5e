"""The field's formats out: a LeRobotDataset (v3.0) and Rerun recordings of recorded episodes.

``waa export lerobot RUN_DIR... --out DIR`` (:mod:`waa.export.lerobot`) and
``waa export rerun RUN_DIR --out FILE.rrd`` (:mod:`waa.export.rerun_log`). Episode folders are read
only through :class:`~waa.traces.reader.EpisodeTrace` and :mod:`waa.traces.steps`, so a folder from
anywhere is exported without reading outside it or running anything in it.
"""
