 sma# ll# A small realpattern studio:à A small real studio: 6 witness cameras ar, 4 tungsten spots3# 
,0 witn000000000000a, 4 wtungsiten ess cameras around a 6 m xspots,
 5 m set, o, 4 tungsten spots 3r