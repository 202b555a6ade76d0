"""Persistence: SQLAlchemy 2.x models (:mod:`.models`), engines and sessions (:mod:`.db`), and one
module per resource holding every query and row write of it: :mod:`.matches`, :mod:`.artifacts`,
:mod:`.jobs`, :mod:`.analyses`, :mod:`.games` (ids from outside: :mod:`.rows`; the shared LRU of
decompressed matches: :mod:`.cache`)."""
