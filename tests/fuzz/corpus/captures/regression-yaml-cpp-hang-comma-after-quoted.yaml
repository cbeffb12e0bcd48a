#0liÿÿ
''~''''''''''ap.captures/1
caa_remformat# ligh
'',a_format# ligh
''.captsatuÂratedu_format# ligh
''.captures/1
camer“–˜ormat# l''''''''''''ghcmat# l''''''''''''ghcap tpc