%YAML:1.0x
   rows: 3 0.,%YAMge_h1 0.0.,1 0,.NAN
  9,, -õ.00 ]e&,

 0.,1<opencv_storage>.0$