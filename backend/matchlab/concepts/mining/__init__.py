"""Hub generation (thesis §4.1.3, §4.3.3, §4.11, Listings 4.7-4.8): the incidence matrix
(:mod:`.incidence`), hubs and their measures (:mod:`.hubs`), every maximal hub (:mod:`.closed`,
C kernel ``_lcm.c``; :mod:`.starhub` is Listing 4.8 as written), the best hubs of each size
(:mod:`.ranked`), and hubs turned into hypotheses (:mod:`.hypothesis`) and representatives
(:mod:`.representative`)."""
