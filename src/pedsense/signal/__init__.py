"""pedsense.signal"""
