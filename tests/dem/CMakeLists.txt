sift_add_test(test_perforated_deck test_perforated_deck.cpp LIBS sift_dem LABELS unit)
sift_add_test(test_contact_laws test_contact_laws.cpp LIBS sift_dem LABELS unit)
sift_add_test(test_engine_physics test_engine_physics.cpp LIBS sift_dem LABELS unit)
sift_add_test(test_deck_contact test_deck_contact.cpp LIBS sift_dem LABELS unit)
