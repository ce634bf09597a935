# Printable artwork of the reference targets (SVG in mm): `deckhand target artwork`.
deckhand_library(deckhand_artwork artwork.cpp nested_artwork.cpp)
target_link_libraries(deckhand_artwork PUBLIC deckhand_targets)
