"""Variable and primitive classification (thesis §4.1.2, §4.3.2, Listings 4.3-4.6): desirability
criteria (:mod:`.criteria`), desirable / undesirable / indifferent primitives (:mod:`.labels`),
significant and common variables (:mod:`.variables`) and bounded ranges (:mod:`.intervals`)."""
