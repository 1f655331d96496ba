"""pedsense.store"""
