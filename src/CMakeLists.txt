# The hardware-free core. Every folder is one library, deckhand_<folder>; only wiring/ may
# include drivers/. cli/ builds the one executable, deckhand.
deckhand_add_subdirectories()
