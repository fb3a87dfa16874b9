"""What a study says: the verdict, the first screen, the figures' captions and the plots."""
