"""pedsense.simulate"""
