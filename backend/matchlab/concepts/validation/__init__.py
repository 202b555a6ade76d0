"""Significance of the analysis: held-out validation and the sign test (thesis §4.3.4, Table 4.13;
:mod:`.heldout`) and how likely a hub is to occur by chance (§4.8, Fig. 4.16; :mod:`.chance`)."""
