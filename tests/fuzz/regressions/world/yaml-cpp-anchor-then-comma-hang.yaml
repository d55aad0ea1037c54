&anchor ,
