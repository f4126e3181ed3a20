"""Analyses of one design, above the maps and the workspaces.

- :mod:`.evaluation`: one design mapped and its workspaces characterized (``samm evaluate``);
- :mod:`.aspects` and :mod:`.cusps`: the design's aspects over (x, y, phi) and its cusp check
  (``samm aspects``, method.md §3.2-3.3);
- :mod:`.uniqueness`: whether a workspace is a uniqueness domain (method.md §3.1);
- :mod:`.dexterity`: the characteristic length that maximizes the conditioning
  (``samm conditioning``);
- :mod:`.compare`: several studies' designs side by side (``samm compare``).
"""
